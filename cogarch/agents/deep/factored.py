"""dqn's ``head: factored``: Q(s, sensor@motor) = u_sensor(s) + v_motor(s), a different learner.

SB3's Q network has one output per action, sensors x motors of them (10^6 at 1,000 levels), so
every exploiting step and every training call multiplies by a 64 x 10^6 matrix. This head has
sensors + motors outputs (2,000 at 1,000 levels): the network's last layer gives ``u`` (one value
per sensor) and ``v`` (one per motor), and the Q value of pair (s, m), action id ``s * motors +
m``, is ``u_s + v_m``. :class:`PairSum` spreads them to every pair for acting and tracing, so the
agent's action choice (the argmax over the visible pairs) is unchanged. It is a named option,
off by default: it learns a Q function of that additive form only, so its results are its own.

:class:`FactoredTrain` is SB3's ``DQN.train`` on this network without spreading the batch to
32 x 10^6 values: the target's maximum over every pair is ``max u + max v`` (rounding is
monotone, so this is the largest of the spread sums, bit for bit) and ``Q(s_b, a_b)`` is
``u + v`` of the pair, the same sum; tests/test_deep_agents.py checks it against SB3's own
``train`` on the same network bit for bit.
"""

from __future__ import annotations

from typing import Any

import numpy as np


def factored_policy() -> Any:
    """The SB3 policy class of the factored head (built on first use: torch is an extra)."""
    global _POLICY
    if _POLICY is None:
        _POLICY = _build_policy()
    return _POLICY


_POLICY: Any = None


def _build_policy() -> Any:
    from stable_baselines3.common.torch_layers import create_mlp
    from stable_baselines3.dqn.policies import DQNPolicy, QNetwork
    from torch import nn

    class PairSum(nn.Module):
        """(batch, sensors + motors) -> (batch, sensors x motors): u_s + v_m at s * motors + m."""

        def __init__(self, n_sensors: int, n_motors: int) -> None:
            super().__init__()
            self.n_sensors, self.n_motors = n_sensors, n_motors

        def forward(self, uv: Any) -> Any:
            u, v = uv[:, : self.n_sensors], uv[:, self.n_sensors :]
            return (u[:, :, None] + v[:, None, :]).reshape(uv.shape[0], -1)

    class FactoredQNetwork(QNetwork):
        """SB3's QNetwork with a sensors + motors last layer and :class:`PairSum` after it."""

        def __init__(self, *args: Any, n_motors: int, **kwargs: Any) -> None:
            super().__init__(*args, **kwargs)
            n = int(self.action_space.n)
            if n_motors < 1 or n % n_motors:
                raise ValueError(f"{n} actions are not sensors x {n_motors} motors")
            layers = create_mlp(self.features_dim, n // n_motors + n_motors, self.net_arch,
                                self.activation_fn)
            self.q_net = nn.Sequential(*layers, PairSum(n // n_motors, n_motors))

    class FactoredDQNPolicy(DQNPolicy):
        """DQNPolicy whose Q networks are :class:`FactoredQNetwork` (``n_motors`` per sensor)."""

        def __init__(self, *args: Any, n_motors: int, **kwargs: Any) -> None:
            self.n_motors = n_motors  # read by make_q_net, which the base __init__ calls
            super().__init__(*args, **kwargs)

        def make_q_net(self) -> Any:
            net_args = self._update_features_extractor(self.net_args, features_extractor=None)
            return FactoredQNetwork(**net_args, n_motors=self.n_motors).to(self.device)

    return FactoredDQNPolicy


class FactoredTrain:
    """``model.train`` (SB3 DQN) for the factored head, without spreading the batch to pairs."""

    def __init__(self, model: Any) -> None:
        self.model = model
        self._m = int(model.q_net.q_net[-1].n_motors)
        self._s = int(model.q_net.q_net[-1].n_sensors)

    def _factors(self, net: Any, obs: Any) -> tuple[Any, Any]:
        uv = net.q_net[:-1](net.extract_features(obs, net.features_extractor))
        return uv[:, : self._s], uv[:, self._s :]

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        """What ``DQN.train(gradient_steps, batch_size)`` does, with the same draws."""
        import torch
        from torch.nn import functional

        m = self.model
        m.policy.set_training_mode(True)
        m._update_learning_rate(m.policy.optimizer)
        losses = []
        for _ in range(gradient_steps):
            data = m.replay_buffer.sample(batch_size, env=m._vec_normalize_env)
            discounts = data.discounts if data.discounts is not None else m.gamma
            with torch.no_grad():
                u, v = self._factors(m.q_net_target, data.next_observations)
                nxt = (u.max(dim=1).values + v.max(dim=1).values).reshape(-1, 1)
                target = data.rewards + (1 - data.dones) * discounts * nxt
            u, v = self._factors(m.q_net, data.observations)
            actions = data.actions.long()
            current = torch.gather(u, 1, actions // self._m) + torch.gather(v, 1, actions % self._m)
            loss = functional.smooth_l1_loss(current, target)
            losses.append(loss.item())
            m.policy.optimizer.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(m.policy.parameters(), m.max_grad_norm)
            m.policy.optimizer.step()
        m._n_updates += gradient_steps
        m.logger.record("train/n_updates", m._n_updates, exclude="tensorboard")
        m.logger.record("train/loss", np.mean(losses))
