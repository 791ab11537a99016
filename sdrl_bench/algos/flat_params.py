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
    """``optimizer``'s Adam over ``segments``, views that tile ``flat.flat``; the optimizer's
    per-parameter state is views into our moment buffers.

    The update is torch's fused Adam kernel (``torch.optim.Adam(fused=True)``'s, called
    directly): one vectorised pass per segment instead of a dozen elementwise ops
    per parameter; the default (for-loop) Adam that SB3 builds computes the same update in
    another order, so the two agree to float32 rounding (and on this CPU the default one is
    also 20 times slower on exactly-zero second moments, e.g. inactive ReLU units). Build it
    after ``FlatParams`` rebound the parameters: it points the optimizer's parameter group at
    the new parameter objects (keeping the group's order) and carries over any state the
    optimizer already had (just loaded from a checkpoint, say).
    """

    def __init__(
        self,
        optimizer: torch.optim.Adam,
        flat: FlatParams,
        group_order: list[nn.Parameter],
        segments: list[torch.Tensor] | None = None,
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
        self.optimizer = optimizer
        self.flat = flat
        self.segments = [p.detach() for p in flat.params] if segments is None else segments
        seg_offsets = [self._offset(t) for t in self.segments]
        if not _tiles(seg_offsets, [t.numel() for t in self.segments], flat.flat.numel()):
            raise ValueError("segments must tile the flat buffer")
        old_state = {
            id(new): optimizer.state.pop(old, None)
            for old, new in zip(group["params"], group_order, strict=True)
        }
        group["params"] = list(group_order)
        self.exp_avg = torch.zeros_like(flat.flat)
        self.exp_avg_sq = torch.zeros_like(flat.flat)
        self._m = [self._like(self.exp_avg, t) for t in self.segments]
        self._v = [self._like(self.exp_avg_sq, t) for t in self.segments]
        step = 0.0
        for param in flat.params:
            state = old_state.get(id(param))
            if state:
                self._like(self.exp_avg, param).copy_(state["exp_avg"])
                self._like(self.exp_avg_sq, param).copy_(state["exp_avg_sq"])
                step = float(state["step"])
        # One step tensor per segment (the functional Adam increments each one it is given).
        self.steps = [torch.tensor(step, dtype=torch.float32) for _ in self.segments]
        self._entries: list[dict[str, torch.Tensor]] = []
        """The state dict installed for each parameter (``load_state_dict`` replaces them)."""
        for param in flat.params:
            k = _segment_of(self._offset(param), seg_offsets, self.segments)
            entry = {
                "step": self.steps[k],
                "exp_avg": self._like(self.exp_avg, param),
                "exp_avg_sq": self._like(self.exp_avg_sq, param),
            }
            optimizer.state[param] = entry
            self._entries.append(entry)

    def _offset(self, tensor: torch.Tensor) -> int:
        return (tensor.data_ptr() - self.flat.flat.data_ptr()) // self.flat.flat.element_size()

    def _like(self, buffer: torch.Tensor, tensor: torch.Tensor) -> torch.Tensor:
        """The view of ``buffer`` at ``tensor``'s place in the flat buffer."""
        offset = self._offset(tensor)
        return buffer[offset : offset + tensor.numel()].view(tensor.shape)

    def is_bound(self) -> bool:
        """True while the optimizer's state is still our buffers (``load_state_dict`` replaces
        it with new tensors)."""
        state = self.optimizer.state
        return all(
            state.get(param) is entry
            for param, entry in zip(self.flat.params, self._entries, strict=True)
        )

    @torch.no_grad()
    def step(self, grads: list[torch.Tensor]) -> None:
        """One Adam step; ``grads`` holds one gradient per segment, in segment order."""
        _fused_adam(self.optimizer, self.segments, grads, self._m, self._v, self.steps)


@torch.no_grad()
def adam_step(optimizer: torch.optim.Adam, grads: list[torch.Tensor]) -> None:
    """``optimizer.step()`` with these gradients (one per parameter of its single group), on
    the optimizer's own state, through torch's fused Adam kernel: for small parameter sets
    (TQC's entropy coefficient) the Optimizer.step machinery costs more than the update."""
    group = optimizer.param_groups[0]
    params = group["params"]
    for param in params:
        if not optimizer.state.get(param):
            optimizer.state[param] = {
                "step": torch.tensor(0.0, dtype=torch.float32),
                "exp_avg": torch.zeros_like(param, memory_format=torch.preserve_format),
                "exp_avg_sq": torch.zeros_like(param, memory_format=torch.preserve_format),
            }
    states = [optimizer.state[p] for p in params]
    _fused_adam(
        optimizer,
        [p.detach() for p in params],
        grads,
        [s["exp_avg"] for s in states],
        [s["exp_avg_sq"] for s in states],
        [s["step"] for s in states],
    )


def _fused_adam(
    optimizer: torch.optim.Adam,
    params: list[torch.Tensor],
    grads: list[torch.Tensor],
    exp_avgs: list[torch.Tensor],
    exp_avg_sqs: list[torch.Tensor],
    steps: list[torch.Tensor],
) -> None:
    """torch's fused Adam kernel with the hyperparameters of ``optimizer``'s single group.

    The kernel walks each tensor's memory in order, so a strided gradient (the gradient of a
    weight read transposed, as the LayerNorm critics' batch-major products do) would be
    applied to the wrong elements: such gradients are made contiguous first."""
    grads = [grad if grad.is_contiguous() else grad.contiguous() for grad in grads]
    group = optimizer.param_groups[0]
    beta1, beta2 = group["betas"]
    # What ``torch.optim.adam``'s fused path runs for tensors on one device and dtype (ours
    # always are), without its grouping and dispatch wrappers, which cost more than the kernel
    # on TQC's small parameter sets.
    torch._foreach_add_(steps, 1)
    torch._fused_adam_(
        params,
        grads,
        exp_avgs,
        exp_avg_sqs,
        [],
        steps,
        amsgrad=False,
        lr=group["lr"],
        beta1=beta1,
        beta2=beta2,
        weight_decay=group["weight_decay"],
        eps=group["eps"],
        maximize=False,
        grad_scale=None,
        found_inf=None,
    )


def _tiles(offsets: list[int], sizes: list[int], total: int) -> bool:
    """Do the (offset, size) pieces cover 0 .. total - 1 exactly once?"""
    position = 0
    for offset, size in sorted(zip(offsets, sizes, strict=True)):
        if offset != position:
            return False
        position += size
    return position == total


def _segment_of(offset: int, offsets: list[int], segments: list[torch.Tensor]) -> int:
    for k, (start, segment) in enumerate(zip(offsets, segments, strict=True)):
        if start <= offset < start + segment.numel():
            return k
    raise ValueError(f"offset {offset} lies in no segment")
