"""A faster forward/backward for the ViNT EfficientNet encoders, with identical parameters and numerics.

:func:`optimize_for_speed` changes *how* the efficientnet_pytorch modules compute, never *what* they hold:
it swaps the class of existing module instances (:mod:`vint_adapt.model.surgery`) for subclasses that
override ``forward`` only, so every
parameter, buffer, ``state_dict`` key and its order stay as they are (checkpoints load and save unchanged,
optimizers built before or after keep working, pickling works). Outputs match the plain model to float
rounding (eval outputs within 1e-5; training-mode randomness is consumed in the same order, so with the same
seed dropout / drop-connect masks are the same and gradients match within float tolerance).

What it changes (each measured on the 2-core CPU, see ``benchmarks/bench_model.py``):

* ``MemoryEfficientSwish`` (a Python autograd Function) -> ``F.silu`` (same function, native kernels).
* ``Conv2dStaticSamePadding`` (``F.pad`` then conv): the padding, fixed for a 224x224 input, is folded into
  the convolution when it is symmetric (all stride-1 convs); asymmetric ones (stride 2) keep the explicit pad,
  because a symmetric pad would shift the sampling grid. 1x1 convs skip the ``Identity`` pad module.
* Depthwise convs whose input is tiny (the last stages see 4x5 and 2x2 maps at 64x85) are computed as one
  batched matmul per channel with a [out_pixels, in_pixels] matrix gathered from the kernel (exactly the same
  sums; oneDNN's depthwise kernels, and above all their backward, are very slow at these sizes).
* Inference copies only (:func:`enable_inference_paths`, used by :mod:`vint_adapt.inference`; under
  ``torch.no_grad``): 1x1 convs run as one matmul over pixels, and the small-map matrices are gathered once per
  weight version; at batch 1 both were per-call overhead. Training, validation and the feature cache keep
  the training kernels, so cached features equal the image path's bit for bit.
* drop-connect multiplies once (``x * (mask / keep)``) instead of dividing then multiplying; same RNG draw.
* Under CPU bf16 autocast the depthwise convs stay in fp32 (oneDNN's bf16 depthwise backward is slow; the
  pointwise convs, most of the FLOPs, take the bf16 matrix units).
* Optional channels_last memory format (faster depthwise / BN kernels on CPU, and on GPU with tensor cores).
* Optional ``torch.compile`` of the encoders (opt-in; see the benchmark for compile time and gain).

Nothing here is CPU-specific: on CUDA the same code runs (the small-map matmul path is enabled on CPU only by
default; cuDNN's depthwise kernels are fine), and bf16 autocast composes with it.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn

from vint_adapt.model.surgery import swap_classes

try:  # efficientnet_pytorch is a hard dependency of the backbone; keep the import local to this module
    from efficientnet_pytorch.model import EfficientNet, MBConvBlock
    from efficientnet_pytorch.utils import Conv2dStaticSamePadding, MemoryEfficientSwish, Swish
except ImportError as exc:  # pragma: no cover
    raise ImportError("vint_adapt.model.fast needs efficientnet_pytorch") from exc

# Depthwise convs with at most this many input pixels use the per-channel matmul formulation (CPU only).
SMALL_MAP_PIXELS = 24


def _padding4(conv: Conv2dStaticSamePadding) -> tuple[int, int, int, int]:
    """The (left, right, top, bottom) static padding of an efficientnet_pytorch conv (zeros if none)."""
    pad = getattr(conv.static_padding, "padding", None)
    if pad is None:
        return (0, 0, 0, 0)
    return tuple(int(p) for p in pad)  # type: ignore[return-value]


def _depthwise_index_map(
    height: int, width: int, kernel: int, stride: int, pad: tuple[int, int, int, int], device: torch.device
) -> tuple[torch.Tensor, torch.Tensor, int, int]:
    """For a depthwise conv over an HxW map: kernel index [O, P] and validity mask [O, P] (O out, P in)."""
    left, right, top, bottom = pad
    out_h = (height + top + bottom - kernel) // stride + 1
    out_w = (width + left + right - kernel) // stride + 1
    oi = torch.arange(out_h).view(out_h, 1, 1, 1)
    oj = torch.arange(out_w).view(1, out_w, 1, 1)
    ii = torch.arange(height).view(1, 1, height, 1)
    jj = torch.arange(width).view(1, 1, 1, width)
    a = ii + top - oi * stride  # kernel row that multiplies input row ii for output row oi
    b = jj + left - oj * stride
    valid = (a >= 0) & (a < kernel) & (b >= 0) & (b < kernel)
    index = torch.where(valid, a * kernel + b, torch.zeros_like(a)).reshape(out_h * out_w, height * width)
    mask = valid.reshape(out_h * out_w, height * width)
    return index.to(device), mask.to(device), out_h, out_w


class FastConv2dStaticSamePadding(Conv2dStaticSamePadding):
    """``Conv2dStaticSamePadding`` with the same parameters and results, computed faster (see module doc)."""

    _fast_input_channels_last: bool = False  # set on an encoder's stem: convert the input images
    _fast_small_maps: bool = True
    _fast_inference: bool = False  # set by :func:`enable_inference_paths` on inference copies only

    def _fast_setup(self) -> None:
        left, right, top, bottom = _padding4(self)
        self._fast_pad4 = (left, right, top, bottom)
        self._fast_symmetric = left == right and top == bottom
        self._fast_index_maps: dict = {}
        self._fast_matrices: dict = {}
        self._fast_pointwise = (tuple(self.kernel_size) == (1, 1) and tuple(self.stride) == (1, 1)
                                and self.groups == 1 and self._fast_pad4 == (0, 0, 0, 0))

    def forward(self, x: torch.Tensor) -> torch.Tensor:  # type: ignore[override]
        if self._fast_input_channels_last and x.dim() == 4:
            x = x.contiguous(memory_format=torch.channels_last)
        pad = self._fast_pad4
        if self._fast_inference and self._fast_pointwise and not torch.is_grad_enabled() and x.device.type == "cpu":
            # inference: a 1x1 conv is a matmul over pixels; oneDNN / im2col add ~40 us a call at batch 1
            out = F.linear(x.permute(0, 2, 3, 1), self.weight.reshape(self.out_channels, self.in_channels), self.bias)
            return out.permute(0, 3, 1, 2)
        depthwise = self.groups > 1 and self.groups == self.in_channels == self.out_channels
        if depthwise and x.device.type == "cpu" and torch.is_autocast_enabled("cpu"):
            # oneDNN's bf16 depthwise backward is 2-4x slower than fp32 on CPU: keep these convs in fp32
            # (they are memory-bound, bf16 buys nothing) and let autocast take the pointwise convs
            with torch.autocast("cpu", enabled=False):
                return self.forward(x.float())
        if (
            depthwise
            and self._fast_small_maps
            and x.device.type == "cpu"
            and x.shape[-2] * x.shape[-1] <= SMALL_MAP_PIXELS
            and self.dilation == (1, 1)
            and self.stride[0] == self.stride[1]
            and self.kernel_size[0] == self.kernel_size[1]
        ):
            return self._small_map_depthwise(x)
        if self._fast_symmetric:
            return F.conv2d(x, self.weight, self.bias, self.stride, (pad[2], pad[0]), self.dilation, self.groups)
        x = F.pad(x, pad)
        return F.conv2d(x, self.weight, self.bias, self.stride, self.padding, self.dilation, self.groups)

    def _small_map_depthwise(self, x: torch.Tensor) -> torch.Tensor:
        n, c, h, w = x.shape
        key = (h, w, x.device)
        maps = self._fast_index_maps.get(key)
        if maps is None:
            maps = _depthwise_index_map(h, w, self.kernel_size[0], self.stride[0], self._fast_pad4, x.device)
            self._fast_index_maps[key] = maps
        index, mask, out_h, out_w = maps
        if not self._fast_inference or torch.is_grad_enabled():
            weight = self.weight.reshape(c, -1)
            matrix = weight[:, index] * mask.to(weight.dtype)  # [C, O, P]; autograd carries the gather
        else:  # inference: gather once per weight version (the gather was a quarter of a batch-1 forward)
            version = (self.weight.dtype, self.weight.data_ptr(), self.weight._version)
            cached = self._fast_matrices.get(key)
            if cached is None or cached[0] != version:
                cached = (version, self.weight.reshape(c, -1)[:, index] * mask.to(self.weight.dtype))
                self._fast_matrices[key] = cached
            matrix = cached[1]
        if torch.is_grad_enabled():
            y = _SmallMapDepthwise.apply(x, matrix, out_h, out_w)
        else:  # the same maths without the autograd Function, so TorchScript can trace it
            y = _small_map_forward(x, matrix, out_h, out_w)
        if self.bias is not None:
            y = y + self.bias.view(1, c, 1, 1)
        return y


def _is_channels_last(x: torch.Tensor) -> bool:
    return x.is_contiguous(memory_format=torch.channels_last) and not x.is_contiguous()


def _to_columns(x: torch.Tensor, dtype: torch.dtype) -> torch.Tensor:
    """[N, C, H, W] (either memory format) -> contiguous [C, H*W, N], in one copy."""
    n, c, h, w = x.shape
    return x.permute(1, 2, 3, 0).reshape(c, h * w, n).to(dtype).contiguous()


def _from_columns(y: torch.Tensor, n: int, height: int, width: int, channels_last: bool) -> torch.Tensor:
    """[C, H*W, N] -> [N, C, H, W] stored channels-last or contiguous, in one copy."""
    c = y.shape[0]
    if channels_last:
        return y.permute(2, 1, 0).contiguous().view(n, height, width, c).permute(0, 3, 1, 2)
    return y.permute(2, 0, 1).contiguous().view(n, c, height, width)


def _small_map_forward(x: torch.Tensor, matrix: torch.Tensor, out_h: int, out_w: int) -> torch.Tensor:
    """y[n, c, o] = sum_p M[c, o, p] x[n, c, p] as one batched matmul over channels, in x's memory format."""
    compute = torch.promote_types(x.dtype, matrix.dtype)
    y = torch.bmm(matrix.to(compute), _to_columns(x, compute))  # [C, O, N]
    return _from_columns(y, x.shape[0], out_h, out_w, _is_channels_last(x))


class _SmallMapDepthwise(torch.autograd.Function):
    """:func:`_small_map_forward` with a hand-written backward (two batched matmuls)."""

    @staticmethod
    def forward(ctx, x: torch.Tensor, matrix: torch.Tensor, out_h: int, out_w: int) -> torch.Tensor:  # type: ignore[override]
        compute = torch.promote_types(x.dtype, matrix.dtype)
        cols, matrix = _to_columns(x, compute), matrix.to(compute)  # [C, P, N]
        ctx.save_for_backward(cols, matrix)
        ctx.shape = tuple(x.shape)
        ctx.x_dtype = x.dtype
        return _from_columns(torch.bmm(matrix, cols), x.shape[0], out_h, out_w, _is_channels_last(x))

    @staticmethod
    def backward(ctx, grad: torch.Tensor):  # type: ignore[override]
        cols, matrix = ctx.saved_tensors
        n, c, h, w = ctx.shape
        g = _to_columns(grad, cols.dtype)  # [C, O, N]
        grad_x = grad_m = None
        if ctx.needs_input_grad[0]:
            gx = torch.bmm(matrix.transpose(1, 2), g)  # [C, P, N]
            grad_x = _from_columns(gx, n, h, w, _is_channels_last(grad)).to(ctx.x_dtype)
        if ctx.needs_input_grad[1]:
            grad_m = torch.bmm(g, cols.transpose(1, 2))  # [C, O, P]
        return grad_x, grad_m, None, None


class FastSwish(MemoryEfficientSwish):
    """``x * sigmoid(x)`` with the native SiLU kernels (same function as ``MemoryEfficientSwish``)."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:  # type: ignore[override]
        return F.silu(x)


class FastMBConvBlock(MBConvBlock):
    """``MBConvBlock`` with a single-multiply drop-connect (same random draw, same result up to rounding)."""

    def forward(self, inputs: torch.Tensor, drop_connect_rate: float | None = None) -> torch.Tensor:  # type: ignore[override]
        x = inputs
        args = self._block_args
        if args.expand_ratio != 1:
            x = self._swish(self._bn0(self._expand_conv(inputs)))
        x = self._swish(self._bn1(self._depthwise_conv(x)))
        if self.has_se:
            squeezed = x.mean((2, 3), keepdim=True)
            squeezed = self._se_expand(self._swish(self._se_reduce(squeezed)))
            x = torch.sigmoid(squeezed) * x
        x = self._bn2(self._project_conv(x))
        if self.id_skip and args.stride == 1 and args.input_filters == args.output_filters:
            if drop_connect_rate and self.training:
                keep = 1.0 - drop_connect_rate
                # the same draw as efficientnet_pytorch.utils.drop_connect
                random = keep + torch.rand([x.shape[0], 1, 1, 1], dtype=x.dtype, device=x.device)
                x = x * (torch.floor(random) / keep)
            x = x + inputs
        return x


# plain efficientnet_pytorch class -> its fast subclass (same state, forward only)
FAST_CLASSES: dict[type, type] = {Conv2dStaticSamePadding: FastConv2dStaticSamePadding, MBConvBlock: FastMBConvBlock,
                                  MemoryEfficientSwish: FastSwish, Swish: FastSwish}


def optimize_encoder(net: EfficientNet, channels_last: bool = True, small_maps: bool = True) -> EfficientNet:
    """Apply the fast forward to one efficientnet_pytorch network in place (a subclass is fine)."""
    swap_classes(net, FAST_CLASSES)
    for module in net.modules():  # every fast conv, already fast ones too: a second call may change small_maps
        if isinstance(module, FastConv2dStaticSamePadding):
            module._fast_setup()
            module._fast_small_maps = small_maps
    stem = getattr(net, "_conv_stem", None)
    if isinstance(stem, FastConv2dStaticSamePadding):
        stem._fast_input_channels_last = channels_last
    if channels_last:
        net.to(memory_format=torch.channels_last)
    return net


def enable_inference_paths(model: nn.Module) -> nn.Module:
    """Let the fast convs of ``model`` (already optimised) use the batch-1 inference kernels under no_grad."""
    for module in model.modules():
        if isinstance(module, FastConv2dStaticSamePadding):
            module._fast_inference = True
    return model


def is_optimized(model: nn.Module) -> bool:
    """Whether :func:`optimize_for_speed` (or :func:`optimize_encoder`) was applied to any part of ``model``."""
    return any(isinstance(m, FastConv2dStaticSamePadding) for m in model.modules())


def optimize_for_speed(
    model: nn.Module, channels_last: bool = True, compile: bool = False, small_maps: bool = True
) -> nn.Module:
    """Make ``model`` (a ViNT or any module holding efficientnet_pytorch encoders) faster, in place.

    Every ``EfficientNet`` inside (the observation encoder, the image goal encoder) gets the fast forward;
    ``state_dict()`` keys, order and values are untouched and results equal the plain model's within float
    rounding. ``channels_last`` stores the 4-D conv weights in NHWC order (values unchanged) and feeds the
    encoders NHWC activations. ``compile=True`` wraps each encoder's ``forward`` / ``extract_features``
    with ``torch.compile`` (opt-in: it costs compile time at the first step and needs a C++ compiler on CPU).
    Returns ``model`` (the same object) for chaining.
    """
    for module in list(model.modules()):
        if isinstance(module, EfficientNet):
            optimize_encoder(module, channels_last=channels_last, small_maps=small_maps)
            if compile:
                # compile the conv trunk only; pooling/dropout and the caller's logic stay eager
                module.extract_features = torch.compile(module.extract_features, dynamic=False)
    return model
