"""A ViT patch encoder with the ViT-S/16 architecture, and loading DINO checkpoints.

Parameter names follow timm's ``VisionTransformer`` and the DINO repository's
``vision_transformer.py`` (``cls_token``, ``pos_embed``, ``patch_embed.proj``,
``blocks.{i}.norm1|attn.qkv|attn.proj|norm2|mlp.fc1|mlp.fc2``, ``norm``), so that a DINO
ViT-S/16 checkpoint (``dino_deitsmall16_pretrain.pth``, or a training checkpoint with
``teacher``/``student`` entries) loads from a user path with :func:`load_dino_checkpoint`.
Nothing downloads.

:data:`VIT_S16` is the full ViT-S/16 (384 wide, 12 blocks, 6 heads, 21.7 M parameters);
:data:`VIT_QUICK` keeps the 16-pixel patches but is 128 wide with 4 blocks (0.9 M parameters),
so that the project's own encoder pretrains on 2 CPU cores in minutes and segments a frame
fast (``graphcloth train encoder`` uses it unless ``--arch vit-s16``).

What a DINO ViT-S/16 checkpoint gives a user: features learnt on ImageNet's 1.3 M images,
which separate fabrics by texture as well as colour and carry over to real photographs, where
an encoder pretrained on a few hundred rendered piles knows only the renderer's look.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path

import torch
from torch import nn

from robots.checks import ArgumentValueError

# ImageNet statistics, as DINO and timm normalise inputs.
IMAGE_MEAN = (0.485, 0.456, 0.406)
IMAGE_STD = (0.229, 0.224, 0.225)


@dataclass(frozen=True)
class VitConfig:
    """ViT shape: ``embed_dim`` wide, ``depth`` blocks of ``num_heads`` heads, square patches.

    ``grid`` is the position-embedding grid (patches per side) the weights were made for;
    other input sizes interpolate it bicubically.
    """

    embed_dim: int = 384
    depth: int = 12
    num_heads: int = 6
    patch_size: int = 16
    mlp_ratio: float = 4.0
    grid: int = 14

    def __post_init__(self) -> None:
        if self.embed_dim % self.num_heads:
            raise ArgumentValueError(
                f"embed_dim {self.embed_dim} must be divisible by num_heads {self.num_heads}"
            )
        if min(self.embed_dim, self.depth, self.num_heads, self.patch_size, self.grid) < 1:
            raise ArgumentValueError(f"every ViT size must be positive, got {self}")

    def to_dict(self) -> dict:
        return asdict(self)


VIT_S16 = VitConfig()
VIT_QUICK = VitConfig(embed_dim=128, depth=4, num_heads=4, grid=8)
VIT_CONFIGS = {"vit-s16": VIT_S16, "quick": VIT_QUICK}


class Attention(nn.Module):
    def __init__(self, dim: int, num_heads: int) -> None:
        super().__init__()
        self.num_heads = num_heads
        self.qkv = nn.Linear(dim, dim * 3)
        self.proj = nn.Linear(dim, dim)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        b, n, c = x.shape
        qkv = self.qkv(x).reshape(b, n, 3, self.num_heads, c // self.num_heads)
        q, k, v = qkv.permute(2, 0, 3, 1, 4)
        x = nn.functional.scaled_dot_product_attention(q, k, v)
        return self.proj(x.transpose(1, 2).reshape(b, n, c))


class Mlp(nn.Module):
    def __init__(self, dim: int, hidden: int) -> None:
        super().__init__()
        self.fc1 = nn.Linear(dim, hidden)
        self.act = nn.GELU()
        self.fc2 = nn.Linear(hidden, dim)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.fc2(self.act(self.fc1(x)))


class Block(nn.Module):
    def __init__(self, dim: int, num_heads: int, mlp_ratio: float) -> None:
        super().__init__()
        self.norm1 = nn.LayerNorm(dim, eps=1e-6)
        self.attn = Attention(dim, num_heads)
        self.norm2 = nn.LayerNorm(dim, eps=1e-6)
        self.mlp = Mlp(dim, int(dim * mlp_ratio))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = x + self.attn(self.norm1(x))
        return x + self.mlp(self.norm2(x))


class PatchEmbed(nn.Module):
    def __init__(self, patch_size: int, dim: int) -> None:
        super().__init__()
        self.proj = nn.Conv2d(3, dim, kernel_size=patch_size, stride=patch_size)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.proj(x)


class PatchEncoder(nn.Module):
    """ViT patch encoder: normalised (B, 3, H, W) images -> (B, D, H/16, W/16) patch features.

    H and W must be multiples of the patch size. ``embed`` and ``forward_embedded`` split the
    forward pass where masked-image pretraining replaces some patch embeddings.
    """

    def __init__(self, config: VitConfig = VIT_S16) -> None:
        super().__init__()
        self.config = config
        dim = config.embed_dim
        self.patch_embed = PatchEmbed(config.patch_size, dim)
        self.cls_token = nn.Parameter(torch.zeros(1, 1, dim))
        self.pos_embed = nn.Parameter(torch.zeros(1, 1 + config.grid**2, dim))
        self.blocks = nn.ModuleList(
            Block(dim, config.num_heads, config.mlp_ratio) for _ in range(config.depth)
        )
        self.norm = nn.LayerNorm(dim, eps=1e-6)
        nn.init.trunc_normal_(self.pos_embed, std=0.02)
        nn.init.trunc_normal_(self.cls_token, std=0.02)
        self.apply(_init_weights)

    def _position(self, rows: int, cols: int) -> torch.Tensor:
        grid = self.config.grid
        if rows == grid and cols == grid:
            return self.pos_embed
        patch = self.pos_embed[:, 1:].reshape(1, grid, grid, -1).permute(0, 3, 1, 2)
        patch = nn.functional.interpolate(
            patch, size=(rows, cols), mode="bicubic", align_corners=False
        )
        patch = patch.permute(0, 2, 3, 1).reshape(1, rows * cols, -1)
        return torch.cat([self.pos_embed[:, :1], patch], dim=1)

    def embed(self, images: torch.Tensor) -> torch.Tensor:
        """Patch embeddings (B, D, H/16, W/16) of normalised (B, 3, H, W) images."""
        p = self.config.patch_size
        if images.ndim != 4 or images.shape[1] != 3:
            raise ArgumentValueError(f"images must be (B, 3, H, W), got {tuple(images.shape)}")
        if images.shape[2] % p or images.shape[3] % p:
            raise ArgumentValueError(
                f"image height and width must be multiples of {p}, got {tuple(images.shape[2:])}"
            )
        return self.patch_embed(images)

    def forward_embedded(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Run the blocks on patch embeddings: (class token (B, D), patches (B, D, h, w))."""
        b, d, rows, cols = x.shape
        x = x.flatten(2).transpose(1, 2)
        x = torch.cat([self.cls_token.expand(b, -1, -1), x], dim=1) + self._position(rows, cols)
        for block in self.blocks:
            x = block(x)
        x = self.norm(x)
        return x[:, 0], x[:, 1:].transpose(1, 2).reshape(b, d, rows, cols)

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        """Patch features (B, D, H/16, W/16) of normalised (B, 3, H, W) images."""
        return self.forward_embedded(self.embed(images))[1]

    def __repr__(self) -> str:
        c = self.config
        return (
            f"PatchEncoder(embed_dim={c.embed_dim}, depth={c.depth}, num_heads={c.num_heads}, "
            f"patch_size={c.patch_size})"
        )


def _init_weights(module: nn.Module) -> None:
    if isinstance(module, nn.Linear):
        nn.init.trunc_normal_(module.weight, std=0.02)
        nn.init.zeros_(module.bias)
    elif isinstance(module, nn.LayerNorm):
        nn.init.ones_(module.weight)
        nn.init.zeros_(module.bias)


def normalise_images(rgb: torch.Tensor) -> torch.Tensor:
    """uint8 (B, H, W, 3) RGB -> float (B, 3, H, W) normalised with ImageNet statistics."""
    x = rgb.permute(0, 3, 1, 2).float() / 255.0
    mean = torch.tensor(IMAGE_MEAN).view(1, 3, 1, 1)
    std = torch.tensor(IMAGE_STD).view(1, 3, 1, 1)
    return (x - mean) / std


def load_dino_checkpoint(path: str | Path, *, key: str = "teacher") -> PatchEncoder:
    """A :class:`PatchEncoder` with a DINO (or timm) ViT checkpoint's weights.

    Parameters
    ----------
    path : str or Path
        A ``.pth`` file (DINO's released backbone weights, or a DINO training checkpoint whose
        ``key`` entry holds the network) or a ``.safetensors`` file, with timm / DINO parameter
        names. Prefixes ``module.`` and ``backbone.`` are stripped; the projection ``head.*``
        is dropped. The architecture (width, depth, position grid) is read from the tensors;
        heads are taken as width / 64 (DINO's and timm's ViTs).
    key : str
        Entry of a training checkpoint to use (``teacher`` as DINO evaluates, or ``student``).

    Raises
    ------
    ValueError
        The file has no ViT weights with these names, or a tensor does not fit.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no checkpoint file at {path}")
    if path.suffix == ".safetensors":
        from safetensors.torch import load_file

        state = load_file(str(path))
    else:
        state = torch.load(path, map_location="cpu", weights_only=True)
    for entry in (key, "model", "state_dict"):
        if isinstance(state, dict) and isinstance(state.get(entry), dict):
            state = state[entry]
            break
    weights: dict[str, torch.Tensor] = {}
    for name, tensor in state.items():
        for prefix in ("module.", "backbone."):
            name = name.removeprefix(prefix)
        if not name.startswith("head."):
            weights[name] = tensor
    if "pos_embed" not in weights or "patch_embed.proj.weight" not in weights:
        raise ArgumentValueError(
            f"{path} has no ViT weights (expected pos_embed and patch_embed.proj.weight, got "
            f"{sorted(weights)[:5]}...)"
        )
    dim = int(weights["pos_embed"].shape[-1])
    depth = 1 + max(int(n.split(".")[1]) for n in weights if n.startswith("blocks."))
    grid = math.isqrt(int(weights["pos_embed"].shape[1]) - 1)
    patch = int(weights["patch_embed.proj.weight"].shape[-1])
    hidden = int(weights["blocks.0.mlp.fc1.weight"].shape[0])
    config = VitConfig(
        embed_dim=dim,
        depth=depth,
        num_heads=max(dim // 64, 1),
        patch_size=patch,
        mlp_ratio=hidden / dim,
        grid=grid,
    )
    encoder = PatchEncoder(config)
    try:
        encoder.load_state_dict(weights, strict=True)
    except RuntimeError as error:
        raise ArgumentValueError(f"{path} does not fit a ViT of {config}: {error}") from None
    return encoder
