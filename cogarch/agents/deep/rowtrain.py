"""SB3 DQN's training step on the rows of the output layer it touches, bit for bit SB3's.

At 1,000 levels the Q network's last layer has 10^6 rows (one per pair) and SB3's ``train``
runs it whole: forward for 32 observations, a dense 10^6 x 64 gradient and Adam over 65 M
weights, although the loss reads one Q value per observation. :class:`RowTrain` computes the
same numbers with only the rows that matter:

- the loss needs ``Q(s_b, a_b)``: the last layer is applied to the batch's actions' rows only
  (padded to a multiple of 64 rows), with the same batch of 32, so each value is the very one
  the full product gives (the product's value for a row does not depend on the other rows);
- its gradient is zero outside those rows, so the backward pass is the same computation on them;
- Adam leaves a weight whose gradient and both moments are zero exactly as it is (its update is
  ``-lr * 0 / (0 + eps)``), so it updates only the rows that ever had a gradient, with torch's
  own Adam on those rows (padded so that the elementwise kernels take the same vector path);
- gradient clipping multiplies by ``min(1, max_norm / (norm + 1e-6))``, exactly 1 while the norm
  is clearly below ``max_norm``; above about 0.999 ``max_norm`` the step falls back to the dense
  gradient, SB3's clipping and torch's Adam over every weight, so no norm is ever approximated.
- the target's maximum over every action is SB3's (the whole target network), computed in
  column blocks of the same batch so that the 32 x 10^6 product is never held at once.

Every piece is elementwise, a reduction over the same terms in the same order, or a matrix
product of the same batch: tests/test_deep_agents.py checks weights, moments and runs for
equality with SB3's ``train`` bit for bit. Used by ``dqn`` above :data:`ROWS_FROM` actions.
"""

from __future__ import annotations

from typing import Any

import numpy as np

#: The dqn agent trains on touched rows from this many actions (paper-18 has 324: SB3's train).
ROWS_FROM = 4096
_PAD = 64  # rows are taken in multiples of this (vector width of every kernel, with margin)
_BLOCK = 1 << 15  # target columns per block of the maximum
_CLIP_MARGIN = 0.999  # below this share of max_norm the clip coefficient is exactly 1


def applies(model: Any) -> bool:
    """True when :class:`RowTrain` computes what ``model.train`` does (plain buffer, Adam)."""
    import torch
    from stable_baselines3.common.buffers import ReplayBuffer

    buf = model.replay_buffer
    opt = model.policy.optimizer
    group = opt.param_groups[0] if len(opt.param_groups) == 1 else {}
    return (
        type(buf) is ReplayBuffer
        and not buf.optimize_memory_usage
        and buf.n_envs == 1
        and model._vec_normalize_env is None
        and type(opt) is torch.optim.Adam
        and not group.get("amsgrad", True)
        and group.get("weight_decay", 1) == 0
        and not group.get("maximize", True)
        and not group.get("foreach")
        and not group.get("fused")
        and not group.get("capturable", True)
        and not group.get("differentiable", True)
        and isinstance(model.q_net.q_net[-1], torch.nn.Linear)
    )


class RowTrain:
    """``model.train`` (SB3 DQN) on the touched rows of the last layer; see the module."""

    def __init__(self, model: Any) -> None:
        import torch

        self.model = model
        self._torch = torch
        last = model.q_net.q_net[-1]
        self._w, self._b = last.weight, last.bias
        self._n = int(self._w.shape[0])
        #: Rows whose Adam moments may be non-zero (every row that has had a gradient), sorted.
        self._touched = np.empty(0, dtype=np.int64)

    # -- helpers -------------------------------------------------------------------------------

    def _padded(self, rows: np.ndarray, taken: np.ndarray | None = None) -> np.ndarray:
        """``rows`` (sorted, unique) plus the first other rows, to a multiple of _PAD rows."""
        want = min(self._n, -(-max(len(rows), 1) // _PAD) * _PAD)
        if want <= len(rows):
            return rows
        busy = rows if taken is None else np.union1d(rows, taken)
        extra: list[int] = []
        i = 0
        inside = set(busy.tolist()) if len(busy) < 4 * _PAD else None
        while len(extra) < want - len(rows) and i < self._n:
            if (i not in inside) if inside is not None else not _member(busy, i):
                extra.append(i)
            i += 1
        if len(extra) < want - len(rows):  # every row is busy: take the rows themselves
            return np.arange(self._n, dtype=np.int64)
        return np.union1d(rows, np.asarray(extra, dtype=np.int64))

    def _target_max(self, next_obs: Any) -> Any:
        """max_a Q_target(s', a) for the batch: SB3's value, computed by column blocks."""
        torch = self._torch
        net = self.model.q_net_target
        with torch.no_grad():
            h = net.q_net[:-1](net.extract_features(next_obs, net.features_extractor))
            last = net.q_net[-1]
            w, b = last.weight, last.bias
            best = None
            for lo in range(0, self._n, _BLOCK):
                hi = min(self._n, lo + _BLOCK)
                block = torch.nn.functional.linear(h, w[lo:hi], b[lo:hi]).max(dim=1).values
                best = block if best is None else torch.maximum(best, block)
        return best

    # -- the step ------------------------------------------------------------------------------

    def train(self, gradient_steps: int, batch_size: int = 100) -> None:
        """What ``DQN.train(gradient_steps, batch_size)`` does, with the same draws."""
        torch = self._torch
        functional = torch.nn.functional
        m = self.model
        m.policy.set_training_mode(True)
        m._update_learning_rate(m.policy.optimizer)
        losses = []
        buf = m.replay_buffer
        qnet = m.q_net
        for _ in range(gradient_steps):
            upper = buf.buffer_size if buf.full else buf.pos
            data = buf._get_samples(np.random.randint(0, upper, size=batch_size))
            discounts = data.discounts if data.discounts is not None else m.gamma
            with torch.no_grad():
                nxt = self._target_max(data.next_observations).reshape(-1, 1)
                target = data.rewards + (1 - data.dones) * discounts * nxt
            actions = data.actions.long().reshape(-1).numpy()
            rows = self._padded(np.unique(actions))
            idx = torch.from_numpy(rows)
            w_rows = self._w.detach()[idx].requires_grad_(True)
            b_rows = self._b.detach()[idx].requires_grad_(True)
            h = qnet.q_net[:-1](qnet.extract_features(data.observations, qnet.features_extractor))
            q_rows = functional.linear(h, w_rows, b_rows)
            where = torch.from_numpy(np.searchsorted(rows, actions)).reshape(-1, 1)
            current = torch.gather(q_rows, dim=1, index=where)
            loss = functional.smooth_l1_loss(current, target)
            losses.append(loss.item())
            m.policy.optimizer.zero_grad()
            loss.backward()
            self._step(rows, w_rows.grad, b_rows.grad)
        m._n_updates += gradient_steps
        m.logger.record("train/n_updates", m._n_updates, exclude="tensorboard")
        m.logger.record("train/loss", np.mean(losses))

    def _step(self, rows: np.ndarray, g_w: Any, g_b: Any) -> None:
        """Clip and Adam, as SB3's train does after ``loss.backward()``."""
        torch = self._torch
        from torch.optim.adam import adam

        m = self.model
        opt = m.policy.optimizer
        max_norm = float(m.max_grad_norm)
        small = [p for p in m.policy.parameters() if p.grad is not None]
        sq = sum(float(torch.linalg.vector_norm(p.grad, dtype=torch.float64)) ** 2 for p in small)
        sq += float(torch.linalg.vector_norm(g_w, dtype=torch.float64)) ** 2
        sq += float(torch.linalg.vector_norm(g_b, dtype=torch.float64)) ** 2
        self._touched = np.union1d(self._touched, rows)
        if sq ** 0.5 >= _CLIP_MARGIN * max_norm:  # SB3's clipping: the dense path, exactly
            idx = torch.from_numpy(rows)
            self._w.grad = torch.zeros_like(self._w).index_copy_(0, idx, g_w)
            self._b.grad = torch.zeros_like(self._b).index_copy_(0, idx, g_b)
            torch.nn.utils.clip_grad_norm_(m.policy.parameters(), m.max_grad_norm)
            opt.step()
            self._w.grad = self._b.grad = None
            return
        # The coefficient is exactly 1: the small layers by torch's Adam as they are, the last
        # layer's touched rows by the same Adam on copies of those rows.
        opt.step()  # the last layer has no .grad: Adam skips it
        group = opt.param_groups[0]
        w_state, b_state = self._state(self._w), self._state(self._b)
        adam_rows = self._padded(self._touched)
        idx = torch.from_numpy(adam_rows)
        at = torch.from_numpy(np.searchsorted(adam_rows, rows))
        grad_w = torch.zeros((len(adam_rows), self._w.shape[1]), dtype=g_w.dtype)
        grad_w.index_copy_(0, at, g_w)
        grad_b = torch.zeros(len(adam_rows), dtype=g_b.dtype).index_copy_(0, at, g_b)
        with torch.no_grad():
            params = [self._w[idx], self._b[idx]]
            avgs = [w_state["exp_avg"][idx], b_state["exp_avg"][idx]]
            sqs = [w_state["exp_avg_sq"][idx], b_state["exp_avg_sq"][idx]]
            beta1, beta2 = group["betas"]
            adam(
                params, [grad_w, grad_b], avgs, sqs, [], [w_state["step"], b_state["step"]],
                amsgrad=False, has_complex=False, beta1=beta1, beta2=beta2, lr=group["lr"],
                weight_decay=group["weight_decay"], eps=group["eps"], maximize=False,
                foreach=group["foreach"], capturable=False, differentiable=False,
                fused=group["fused"], grad_scale=getattr(opt, "grad_scale", None),
                found_inf=getattr(opt, "found_inf", None),
                decoupled_weight_decay=group["decoupled_weight_decay"],
            )
            self._w.index_copy_(0, idx, params[0])
            self._b.index_copy_(0, idx, params[1])
            w_state["exp_avg"].index_copy_(0, idx, avgs[0])
            b_state["exp_avg"].index_copy_(0, idx, avgs[1])
            w_state["exp_avg_sq"].index_copy_(0, idx, sqs[0])
            b_state["exp_avg_sq"].index_copy_(0, idx, sqs[1])

    def _state(self, p: Any) -> dict:
        """Adam's state of ``p``, created as torch's Adam creates it on its first step."""
        torch = self._torch
        state = self.model.policy.optimizer.state[p]
        if len(state) == 0:
            state["step"] = torch.tensor(0.0, dtype=torch.get_default_dtype(), device="cpu")
            state["exp_avg"] = torch.zeros_like(p, memory_format=torch.preserve_format)
            state["exp_avg_sq"] = torch.zeros_like(p, memory_format=torch.preserve_format)
        return state


def _member(sorted_rows: np.ndarray, i: int) -> bool:
    j = int(np.searchsorted(sorted_rows, i))
    return j < len(sorted_rows) and int(sorted_rows[j]) == i
