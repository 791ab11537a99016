"""A module's parameters in one flat buffer, and torch's Adam run over that buffer.

A TQC gradient step on a CPU spends much of its time in per-tensor bookkeeping: Adam and the
Polyak update touch each weight and bias separately (a dozen small kernels per tensor). Here
each parameter of a module is rebound as a view into one contiguous buffer, so an Adam step or
a Polyak update is a handful of kernels over one tensor, whatever the number of layers. The
modules, their ``state_dict`` (SB3's saved format) and the optimizer's per-parameter state
(``exp_avg``, ``exp_avg_sq``, ``step``, as views into flat moment buffers) stay torch's own, so a
checkpoint loads into a stock optimizer and vice versa.
"""

from __future__ import annotations

import math

import torch
from torch import nn


class FlatParams:
    """``params`` (module, attribute name) rebound, in this order, into one flat buffer."""

    def __init__(self, params: list[tuple[nn.Module, str]]) -> None:
        self._slots = params
        tensors = [getattr(module, name).detach() for module, name in params]
        self.flat = torch.cat([t.reshape(-1) for t in tensors])
        self.offsets: list[int] = []
        offset = 0
        for (module, name), tensor in zip(params, tensors, strict=True):
            old = getattr(module, name)
            view = self.flat[offset : offset + tensor.numel()].view(tensor.shape)
            setattr(module, name, nn.Parameter(view, requires_grad=old.requires_grad))
            self.offsets.append(offset)
            offset += tensor.numel()

    @property
    def params(self) -> list[nn.Parameter]:
        return [getattr(module, name) for module, name in self._slots]

    def span(self, first: int, count: int) -> torch.Tensor:
        """The flat elements of parameters ``first .. first + count - 1`` (contiguous)."""
        start = self.offsets[first]
        last = first + count - 1
        return self.flat[start : self.offsets[last] + self.params[last].numel()]

    def is_bound(self) -> bool:
        """True while every parameter still lives in the buffer (``Module.to`` or a load that
        replaces parameters would break that)."""
        base = self.flat.data_ptr()
        size = self.flat.element_size()
        return all(
            p.data_ptr() == base + off * size
            for p, off in zip(self.params, self.offsets, strict=True)
        )

    def gather(self, grads: list[torch.Tensor | None]) -> torch.Tensor:
        """One flat gradient from per-parameter ones (None counts as zero)."""
        return torch.cat(
            [
                (torch.zeros_like(p) if g is None else g).reshape(-1)
                for p, g in zip(self.params, grads, strict=True)
            ]
        )


def unsupported_reason(optimizer: torch.optim.Optimizer) -> str | None:
    """Why ``FlatAdam`` cannot run this optimizer's step, or None if it can."""
    if type(optimizer) is not torch.optim.Adam:
        return f"optimizer_class {type(optimizer).__name__} (only torch.optim.Adam)"
    if len(optimizer.param_groups) != 1:
        return "several optimizer parameter groups"
    group = optimizer.param_groups[0]
    for key in ("amsgrad", "maximize", "capturable", "differentiable", "decoupled_weight_decay"):
        if group.get(key):
            return f"optimizer_kwargs {key}=True"
    if group.get("fused"):
        return "optimizer_kwargs fused=True"
    return None


class FlatAdam:
    """``optimizer``'s Adam over ``flat.flat``; its per-parameter state is views into ours.

    Build it after ``FlatParams`` rebound the parameters: it points the optimizer's parameter
    group at the new parameter objects (the group's order is kept) and carries over any state
    the optimizer already had (e.g. just loaded from a checkpoint).
    """

    def __init__(
        self, optimizer: torch.optim.Adam, flat: FlatParams, group_order: list[nn.Parameter]
    ) -> None:
        reason = unsupported_reason(optimizer)
        if reason is not None:
            raise ValueError(f"FlatAdam does not support {reason}")
        group = optimizer.param_groups[0]
        if len(group["params"]) != len(group_order):
            raise ValueError(
                f"the optimizer holds {len(group['params'])} parameters, "
                f"expected {len(group_order)}"
            )
        if {id(p) for p in group_order} != {id(p) for p in flat.params}:
            raise ValueError("group_order must hold exactly the flat buffer's parameters")
        old_state = {
            id(new): optimizer.state.pop(old, None)
            for old, new in zip(group["params"], group_order, strict=True)
        }
        group["params"] = list(group_order)
        self.optimizer = optimizer
        self.flat = flat
        self.exp_avg = torch.zeros_like(flat.flat)
        self.exp_avg_sq = torch.zeros_like(flat.flat)
        self._denom = torch.empty_like(flat.flat)
        step = 0.0
        self._views: list[tuple[torch.Tensor, torch.Tensor]] = []
        for param, offset in zip(flat.params, flat.offsets, strict=True):
            n = param.numel()
            m = self.exp_avg[offset : offset + n].view(param.shape)
            v = self.exp_avg_sq[offset : offset + n].view(param.shape)
            state = old_state.get(id(param))
            if state:
                m.copy_(state["exp_avg"])
                v.copy_(state["exp_avg_sq"])
                step = float(state["step"])
            self._views.append((m, v))
        self.step_count = torch.tensor(step, dtype=torch.float32)
        for param, (m, v) in zip(flat.params, self._views, strict=True):
            optimizer.state[param] = {"step": self.step_count, "exp_avg": m, "exp_avg_sq": v}

    def is_bound(self) -> bool:
        """True while the optimizer's state is still our buffers (``load_state_dict`` replaces
        it with new tensors)."""
        state = self.optimizer.state
        for param, (m, _) in zip(self.flat.params, self._views, strict=True):
            entry = state.get(param)
            if entry is None or entry.get("step") is not self.step_count:
                return False
            if entry["exp_avg"].data_ptr() != m.data_ptr():
                return False
        return True

    @torch.no_grad()
    def step(self, flat_grad: torch.Tensor) -> None:
        """One step of torch's Adam (``_single_tensor_adam``, op for op) on the whole buffer,
        except that ``sqrt(exp_avg_sq)`` is taken of ``exp_avg_sq + 2**-126``.

        On this CPU (torch 2.13, AVX-512) ``sqrt`` is about 20 times slower on exact zeros than
        on any other value, and ``exp_avg_sq`` is exactly zero wherever a gradient has always
        been zero (inactive ReLU units, constant inputs): in a TQC step that cost more than the
        rest of the Adam update. The smallest normal float32 changes no result: it vanishes
        when added to any ``exp_avg_sq`` above 2**-100, and its square root (2**-63) vanishes
        against ``eps`` (tested bit for bit against ``torch.optim.Adam``)."""
        group = self.optimizer.param_groups[0]
        beta1, beta2 = group["betas"]
        lr, eps, weight_decay = group["lr"], group["eps"], group["weight_decay"]
        param, grad = self.flat.flat, flat_grad
        self.step_count += 1
        if weight_decay != 0:
            grad = grad.add(param, alpha=weight_decay)
        self.exp_avg.lerp_(grad, 1 - beta1)
        self.exp_avg_sq.mul_(beta2).addcmul_(grad, grad, value=1 - beta2)
        step = float(self.step_count)
        bias_correction1 = 1 - beta1**step
        bias_correction2 = 1 - beta2**step
        step_size = lr / bias_correction1
        denom = torch.add(self.exp_avg_sq, _SMALLEST_NORMAL, out=self._denom).sqrt_()
        denom.div_(math.sqrt(bias_correction2)).add_(eps)
        param.addcdiv_(self.exp_avg, denom, value=-step_size)


_SMALLEST_NORMAL = 2.0**-126
