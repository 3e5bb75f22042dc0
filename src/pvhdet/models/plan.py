"""The projection geometry of a batch: which (voxel, view) pairs are valid and where they sample.

Each voxel centre is projected into every view; a view is *valid* for a voxel when the
projection lies inside the view's real image content and ``depth_sign * z_cam > 0``. The content
is the whole image unless augmentation resized the view below the network size and padded it
with zeros: a voxel seen only in the padding is not seen by that view (for the feature mean and
for the visual hull alike). Features are bilinearly
sampled (zero outside the feature map, exactly as ``grid_sample(align_corners=False,
padding_mode="zeros")``) and averaged over the valid views; voxels no view sees are zero.

A :class:`SamplingPlan` is computed once per batch (by the lifter, which caches it while the
cameras do not change) and shared by the feature volume (:mod:`.lifter`) and the occupancy
volume (:mod:`.occupancy`). It lists only the (voxel, view) pairs that are valid, sorted by
voxel, with the four bilinear corners of each, so a lift is a single ``embedding_bag`` call:
invalid voxels cost nothing and the V per-view volumes are never materialised.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import torch
import torch.nn.functional as F

from pvhdet.models.bags import onnx_exporting, weighted_bag_sum


@dataclass(frozen=True)
class SamplingPlan:
    """Valid (voxel, view) samples of a batch, sorted by voxel. ``E`` = number of valid pairs.

    voxel:   E      flat voxel index in [0, B * N), N = Z * Y * X
    corner:  E x 4  flat feature-pixel index in [0, B * V * h * w) of the bilinear corners (int32
                    when every index fits, like count and bag_offset)
    weight:  E x 4  bilinear weights (0 for corners outside the feature map)
    count:   B * N  number of valid views per voxel
    bag_offset:  B * N  start of each voxel's corners in ``corner.reshape(-1)`` (embedding_bag offsets)
    mean_weight: E x 4  ``weight / count`` of the pair's voxel (the mean over valid views)
    """

    voxel: torch.Tensor
    corner: torch.Tensor
    weight: torch.Tensor
    count: torch.Tensor
    bag_offset: torch.Tensor
    mean_weight: torch.Tensor
    batch: int
    views: int
    volume: tuple[int, int, int]  # (Z, Y, X)
    feat_size: tuple[int, int]  # (h, w)

    def sample(self, table: torch.Tensor, mean: bool) -> torch.Tensor:
        """Bilinear samples of a channels-last ``table`` ((B*V*h*w) x C).

        mean=True: mean over valid views per voxel -> (B*N) x C (one fused embedding_bag).
        mean=False: one sample per valid pair -> E x C.
        (While exported to ONNX: :func:`.bags.weighted_bag_sum` per pair, then one ``index_add``.)
        """
        if not mean:
            return weighted_bag_sum(table, self.corner, self.weight)
        if onnx_exporting():
            pairs = weighted_bag_sum(table, self.corner, self.mean_weight)  # E x C
            return table.new_zeros(self.count.numel(), table.shape[1]).index_add(0, self.voxel.long(), pairs)
        weights = self.mean_weight.reshape(-1).to(table.dtype)
        return F.embedding_bag(self.corner.reshape(-1), table, self.bag_offset, mode="sum", per_sample_weights=weights)


def full_content(batch: int, views: int, image_size: tuple[int, int]) -> torch.Tensor:
    """B x V x 4 content boxes ``(u0, v0, u1, v1)`` covering whole H x W images (pixel edges)."""
    H, W = image_size
    return torch.tensor([-0.5, -0.5, W - 0.5, H - 0.5], dtype=torch.float64).expand(batch, views, 4)


def build_plan(
    voxel_xyz: torch.Tensor,
    pix_T_world: torch.Tensor,
    depth_sign: torch.Tensor,
    image_size: tuple[int, int],
    feat_size: tuple[int, int],
    volume: tuple[int, int, int],
    content: torch.Tensor | None = None,
) -> SamplingPlan:
    """The sampling plan of ``voxel_xyz`` (N x 3 world metres) in B x V cameras.

    pix_T_world: B x V x 3 x 4 projections of the network-input images (H x W = image_size);
    depth_sign: B x V; content: B x V x 4 pixel-edge boxes ``(u0, v0, u1, v1)`` of each view's
    real image content (None: the whole image); features are h x w = feat_size, aligned with
    the image as a stride-s map (feature pixel j covers image pixels [s*j, s*j + s)).
    """
    B, V = pix_T_world.shape[:2]
    h, w = feat_size
    N = voxel_xyz.shape[0]
    content = full_content(B, V, image_size) if content is None else content
    with torch.no_grad():
        voxel, view, xf, yf, count = _valid_projections(voxel_xyz, pix_T_world, depth_sign, content, image_size, feat_size)
        x0, y0 = xf.floor(), yf.floor()
        ax, ay = (xf - x0).float(), (yf - y0).float()  # fractions taken in float64: exact at 1280 px
        del xf, yf
        index = torch.int32 if max(B * V * h * w, 4 * len(voxel)) < 2**31 else torch.int64  # int32 halves the plan
        x0, y0 = x0.to(index), y0.to(index)
        # each axis's weights of its low and high corner, 0 for a corner outside the feature map (E each)
        wx0, wx1 = (1 - ax).mul_((x0 >= 0) & (x0 < w)), ax.mul_((x0 >= -1) & (x0 < w - 1))
        wy0, wy1 = (1 - ay).mul_((y0 >= 0) & (y0 < h)), ay.mul_((y0 >= -1) & (y0 < h - 1))
        weight = torch.stack([wx0 * wy0, wx1 * wy0, wx0 * wy1, wx1 * wy1], 1)  # E x 4: (x0,y0) (x1,y0) (x0,y1) (x1,y1)
        first = view.to(index) * h  # each pair's view's first feature row
        row0, row1 = (first + y0.clamp(0, h - 1)).mul_(w), (first + (y0 + 1).clamp_(0, h - 1)).mul_(w)
        x1 = (x0 + 1).clamp_(0, w - 1)
        x0.clamp_(0, w - 1)
        corner = torch.stack([row0 + x0, row0 + x1, row1 + x0, row1 + x1], 1)  # E x 4, the order of weight
        del wx0, wx1, wy0, wy1, first, row0, row1, x0, x1, y0
        warn_blind_views(torch.bincount(view, minlength=B * V).reshape(B, V), N)
        count = count.to(index)
        bag_offset = torch.zeros_like(count)
        bag_offset[1:] = torch.cumsum(count, 0, dtype=index)[:-1] * 4
        mean_weight = weight / count[voxel].to(weight.dtype)[:, None]  # every listed voxel has count >= 1
    return SamplingPlan(
        voxel=voxel,
        corner=corner,
        weight=weight,
        count=count,
        bag_offset=bag_offset,
        mean_weight=mean_weight,
        batch=B,
        views=V,
        volume=volume,
        feat_size=(h, w),
    )


def warn_blind_views(pairs_per_view: torch.Tensor, voxels: int) -> None:
    """Warn (once per message) about views that see none of the voxels (B x V valid-pair counts):
    a wrong calibration, or a camera pointed away from the area; they add nothing to the volume."""
    blind = sorted({int(v) for v in (pairs_per_view == 0).nonzero()[:, 1]})
    if blind:
        warnings.warn(f"view(s) {blind} see none of the {voxels} voxels: check their calibration; the lift averages the other views", stacklevel=3)


def _valid_projections(
    voxel_xyz: torch.Tensor,
    pix_T_world: torch.Tensor,
    depth_sign: torch.Tensor,
    content: torch.Tensor,
    image_size: tuple[int, int],
    feat_size: tuple[int, int],
    chunk: int = 1 << 16,
) -> tuple[torch.Tensor, ...]:
    """The valid (voxel, view) pairs sorted by flat voxel then view: their flat indices (E each,
    int64: voxel in [0, B * N), view in [0, B * V)), their feature-pixel coordinates (E each,
    float64), and each voxel's number of valid views (B * N, int64). Projected in float64 into
    all V views of a sample at once, ``chunk`` voxels at a time (one ``n x 3 @ 3 x 3V`` product,
    voxel-major, so the valid pairs come out sorted); no B x V x N intermediate is materialised."""
    H, W = image_size
    h, w = feat_size
    B, V = pix_T_world.shape[:2]
    N = voxel_xyz.shape[0]
    P, sign = pix_T_world.double(), depth_sign.double()  # B x V x 3 x 4, B x V
    box = content.double().to(P.device)  # B x V x 4
    parts = []
    for bi in range(B):
        rows = P[bi].reshape(V * 3, 4)  # (view, u/v/w) x 4
        u0, v0, u1, v1 = box[bi].unbind(-1)  # V each
        for start in range(0, N, chunk):
            hom = torch.addmm(rows[:, 3], voxel_xyz[start : start + chunk].double(), rows[:, :3].T).view(-1, V, 3)  # n x V x 3
            depth = hom[..., 2]  # n x V; u, v are not finite where it is 0, and such pairs fail the depth test
            u, v = hom[..., 0] / depth, hom[..., 1] / depth
            valid = (sign[bi] * depth > 1e-6) & (u >= u0) & (u <= u1) & (v >= v0) & (v <= v1)  # n x V
            pair = valid.view(-1).nonzero().squeeze(1)  # flat (n, v) indices, sorted
            n = pair.div(V, rounding_mode="floor")
            xf = (u.view(-1).index_select(0, pair) + 0.5) * (w / W) - 0.5  # feature-pixel coordinates
            yf = (v.view(-1).index_select(0, pair) + 0.5) * (h / H) - 0.5
            parts.append((n + (bi * N + start), pair - n * V + bi * V, xf, yf, valid.sum(1)))
    return tuple(torch.cat(p) for p in zip(*parts))
