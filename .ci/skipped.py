"""Print the node ids of the tests a pytest JUnit XML report marks skipped, one per line.

CI runs the README's test command first (only the dev extra installed, so tests needing an
optional extra skip with their reason), then installs the extras and reruns exactly the
tests that skipped.
"""

from __future__ import annotations

import sys
import xml.etree.ElementTree as ET  # our own pytest's report, not outside input


def skipped(report: str) -> list[str]:
    ids = []
    for case in ET.parse(report).getroot().iter("testcase"):
        if case.find("skipped") is None:
            continue
        module = case.get("classname", "")
        name = case.get("name", "")
        if not module:  # a whole module skipped at import: name is its dotted path
            ids.append(name.replace(".", "/") + ".py")
            continue
        parts = module.split(".")
        # classname is "tests.test_mod" or "tests.test_mod.TestClass"
        path_parts, cls = parts, []
        while path_parts and not path_parts[-1].startswith("test_"):
            cls.insert(0, path_parts.pop())
        ids.append("::".join(["/".join(path_parts) + ".py", *cls, name]))
    return ids


if __name__ == "__main__":
    print("\n".join(skipped(sys.argv[1])))
