"""Frames of SupercavDepth-v0: ``render_mode="rgb_array"`` (and ``"human"`` through pygame).

A frame is an (H, W, 3) uint8 array, 400 × 600 by default, drawn by pure numpy rasterisation
(no display, no extra dependency; about 2 ms a frame on a shared 2-core machine,
``benchmarks/render_cost.py``). Three panels:

* **Cavity view** (top, full width): the vehicle and its cavity in a side view that follows the
  vehicle (centre of gravity at a fixed point a little below the panel's middle, travelling to
  the right). Vertical distances
  are drawn ``RADIAL_EXAGGERATION`` (4) × the horizontal scale, so small angles (θ, α, Θ of a
  degree or two) appear about 4 × steeper. Shown: the cavity outline (light), the body silhouette
  at its pitch θ (dark; the part outside the cavity outline, i.e. wetted, in orange), the head
  rudder (cavitator disk, red bar at the nose, drawn 3 × its size, its deflection k exaggerated
  like the rest), the water surface (sky above it) and the target depth (dashed green) when they
  fall inside the panel, and the cause of termination when an episode has ended.
* **Depth trace** (bottom left): depth against time over the episode so far, with the water
  surface (0 m) and the target depth (dashed green); the time axis spans
  the whole episode (at most ``TRACE_WINDOW``, 10 s) and scrolls beyond it.
* **Gauges** (bottom right): α against ±α_S (bar from 0 to α, green, red when
  |α| > ``ALPHA_WARN`` · α_S; black ticks at ±α_S, red ticks at ±ALPHA_WARN · α_S, a thin
  black mark at the step's peak |α|), and the head rudder k over its command range
  k_0 ± k_auth (bar from the trim k_0, a triangle at the command k_c); time and depth error.

Cavity (`cavity_size`, `cavity_radius`): a disk cavitator of radius R_n = √(A_d/π) (9.88 mm)
and drag coefficient C_x = 0.82(1 + σ) at the cavitation number σ of the params (docs/model.md §4).
Maximum radius R_max = R_n √(C_x/σ) (117.7 mm) and length L_c = 2 R_n √(C_x ln(1/σ)) / σ
(7.01 m), Garabedian's asymptotic formulas; the outline is Garabedian's ellipsoid (Logvinovich's
profile far from the cavitator), R(x) = R_max √(1 − (1 − 2x/L_c)²) at a distance x behind the
cavitator, never below R_n. The cavity's axis runs straight aft from the cavitator along the
current velocity (flight-path angle Θ = θ − α); σ is the params' constant, not the local depth's.
Out of scope: the cavity's curvature along a curved path, its memory (docs/model.md §6), its
deformation by gravity; near the surface the cavity is simply cut off above the water line (no
venting model).

Body (illustrative; docs/model.md §4 gives only calibre, length and the cavitator's lever arm): a cone
from the cavitator's radius at the nose to the body radius at ``BODY_CONE_FRACTION`` · L, then a
cylinder to the tail. The centre of gravity is m_d^d L / C_D^d (1.20 m) behind the nose, the
cavitator's lever arm of eqs. (8) and (11). The body pitches about it by θ; the cavity starts at
the nose, so the tail sits L sin α below the cavity's axis.

Rendering reads only what `SupercavDepthEnv` hands it (the ``info`` dict of ``reset`` and
``step``); it never touches the env's state or random generator.

`episode_frames` and `strip` make a strip of frames from one seeded episode; ``python -m train
render --out docs/figures/render_strip.png --policy ppo`` writes the README's.
"""

from __future__ import annotations

import functools
import math
import os
import sys
from collections import deque
from collections.abc import Mapping, Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from .params import DISK_DRAG_COEFFICIENT, VehicleParams
from .registration import ENV_ID
from .task import steps_for, termination_name

# --- drawing constants (documented; none of them is physics) ------------------------------------
WIDTH = 600
"""px: default frame width."""
HEIGHT = 400
"""px: default frame height."""
RADIAL_EXAGGERATION = 4.0
"""-: vertical scale / horizontal scale of the cavity view (angles appear about this × steeper)."""
ALPHA_WARN = 0.8
"""-: fraction of α_S above which the α gauge turns red."""
BODY_CONE_FRACTION = 0.8
"""-: fraction of the body length over which the conical forebody reaches the body radius."""
CAVITATOR_DRAW_SCALE = 3.0
"""-: the cavitator disk is drawn this × its (exaggerated) radius, so its tilt is visible."""
TRACE_WINDOW = 10.0
"""s: longest time span of the depth trace; longer episodes scroll."""
DEPTH_VIEW_ABOVE = 0.5
"""m: the depth trace shows from this much above the surface ..."""
DEPTH_VIEW_BELOW_TARGET = 2.5
"""m: ... to this much below the target depth."""
CAVITY_SAMPLES = 40
"""-: points along each side of the cavity outline."""

# Colours (RGB uint8).
SKY = (214, 232, 245)
WATER = (38, 92, 150)
CAVITY = (200, 224, 240)
BODY = (70, 72, 80)
WETTED = (235, 140, 40)
CAVITATOR = (220, 30, 30)
SURFACE = (10, 40, 90)
TARGET = (40, 170, 60)
PANEL = (245, 245, 242)
TRACE_WATER = (222, 236, 248)
GRID = (200, 205, 212)
INK = (25, 25, 30)
TRACE = (20, 50, 120)
MARKER = (230, 90, 20)
GAUGE_BACK = (215, 215, 215)
ALPHA_OK = (40, 160, 70)
ALPHA_RED = (215, 25, 25)
RUDDER_FILL = (70, 110, 190)
WHITE = (255, 255, 255)


# --- cavity and body geometry (SI units) ---------------------------------------------------------
def cavity_size(params: VehicleParams) -> tuple[float, float, float]:
    """(R_n, R_max, L_c) in m: cavitator radius, maximum cavity radius, cavity length.

    R_n = √(A_d/π); C_x = 0.82 (1 + σ); R_max = R_n √(C_x/σ); L_c = 2 R_n √(C_x ln(1/σ)) / σ
    (Garabedian). Defaults: 9.88 mm, 117.7 mm, 7.01 m (docs/model.md §4). Raises ValueError if
    σ (``params.cavitation_number``) is not in (0, 1): no finite supercavity to draw.
    """
    sigma = params.cavitation_number
    if not 0.0 < sigma < 1.0:
        raise ValueError(f"params.cavitation_number must be in (0, 1) to draw a finite cavity, "
                         f"got {sigma!r}")
    r_n = math.sqrt(params.cavitator_area / math.pi)
    c_x = DISK_DRAG_COEFFICIENT * (1.0 + sigma)
    r_max = r_n * math.sqrt(c_x / sigma)
    length = 2.0 * r_n * math.sqrt(c_x * math.log(1.0 / sigma)) / sigma
    return r_n, r_max, length


def cavity_radius(x: np.ndarray, params: VehicleParams) -> np.ndarray:
    """Cavity radius R(x), m, at distances ``x`` (m, array) behind the cavitator: Garabedian's
    ellipsoid R_max √(1 − (1 − 2x/L_c)²), at least R_n, and 0 outside [0, L_c]."""
    r_n, r_max, length = cavity_size(params)
    x = np.asarray(x, dtype=np.float64)
    s = 1.0 - 2.0 * x / length
    r = r_max * np.sqrt(np.clip(1.0 - s * s, 0.0, None))
    return np.where((x >= 0) & (x <= length), np.maximum(r, r_n), 0.0)


def cg_from_nose(params: VehicleParams) -> float:
    """m: distance of the centre of gravity behind the nose, the cavitator's lever arm
    m_d^d L / C_D^d of eqs. (8) and (11) (1.20 m at the defaults)."""
    return params.moment_rudder * params.length / params.lift_rudder


# --- rasterisation primitives (pure numpy) -------------------------------------------------------
def _rgb(colour: Sequence[int]) -> np.ndarray:
    return np.asarray(colour, dtype=np.uint8)


Box = tuple[slice, slice]
"""(rows, columns) slices of an image: the bounding box of a drawn shape."""


def polygon_mask(xs: np.ndarray, ys: np.ndarray, height: int, width: int
                 ) -> tuple[np.ndarray, Box]:
    """Boolean (height, width) mask of the pixels whose centres (column c, row r at (c, r))
    lie inside the polygon with vertices (xs, ys) in px (even-odd rule, scanline fill), and the
    mask's bounding box (only pixels inside it can be True)."""
    mask = np.zeros((height, width), dtype=bool)
    xs = np.asarray(xs, dtype=np.float64)
    ys = np.asarray(ys, dtype=np.float64)
    r0 = max(int(math.ceil(ys.min())), 0)
    r1 = min(int(math.floor(ys.max())), height - 1)
    c0 = max(int(math.floor(xs.min())), 0)
    c1 = min(int(math.ceil(xs.max())), width - 1)
    box = (slice(r0, max(r1 + 1, r0)), slice(c0, max(c1 + 1, c0)))
    if r1 < r0 or c1 < c0:
        return mask, box
    rows = np.arange(r0, r1 + 1, dtype=np.float64)[:, None]
    xa, ya = xs[None, :], ys[None, :]
    xb = np.concatenate([xs[1:], xs[:1]])[None, :]
    yb = np.concatenate([ys[1:], ys[:1]])[None, :]
    cross = (ya <= rows) != (yb <= rows)
    with np.errstate(divide="ignore", invalid="ignore"):
        xc = xa + (rows - ya) * (xb - xa) / (yb - ya)
    xc = np.sort(np.where(cross, xc, np.inf), axis=1)
    n_pairs = int(cross.sum(axis=1).max()) // 2
    if n_pairs == 0:
        return mask, box
    cols = np.arange(c0, c1 + 1, dtype=np.float64)[None, :]
    inside = mask[box]
    for i in range(n_pairs):  # pixel c is inside a span [a, b) if a <= c < b
        inside |= (cols >= xc[:, 2 * i:2 * i + 1]) & (cols < xc[:, 2 * i + 1:2 * i + 2])
    return mask, box


def _pixels(img: np.ndarray) -> np.ndarray:
    """(H, W) view of an (H, W, 3) uint8 image whose elements are whole 3-byte pixels (so a
    masked fill is one 2-D operation, about 8 × faster than boolean indexing of (H, W, 3))."""
    h, w = img.shape[:2]
    return img.reshape(h, w * 3).view("V3")


def paint(img: np.ndarray, mask: np.ndarray, colour: Sequence[int], box: Box | None = None
          ) -> None:
    """Set the pixels of ``img`` (H, W, 3) uint8, C-contiguous rows, where ``mask`` (H, W);
    only inside ``box`` if given."""
    px = _pixels(img)
    if box is not None:
        px, mask = px[box], mask[box]
    np.copyto(px, _rgb(colour).view("V3")[0], where=mask)


def _polyline_pixels(xs: np.ndarray, ys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Integer pixel coordinates along a polyline (one sample per px of the longer axis)."""
    xs = np.asarray(xs, dtype=np.float64)
    ys = np.asarray(ys, dtype=np.float64)
    if xs.size == 1:
        return np.rint(xs).astype(np.intp), np.rint(ys).astype(np.intp)
    dx, dy = np.diff(xs), np.diff(ys)
    n = np.maximum(np.ceil(np.maximum(np.abs(dx), np.abs(dy))), 1).astype(np.intp)
    seg = np.repeat(np.arange(n.size), n)
    frac = (np.arange(seg.size) - np.repeat(np.cumsum(n) - n, n)) / np.repeat(n, n)
    px = np.append(xs[:-1][seg] + frac * dx[seg], xs[-1])
    py = np.append(ys[:-1][seg] + frac * dy[seg], ys[-1])
    return np.rint(px).astype(np.intp), np.rint(py).astype(np.intp)


def draw_polyline(img: np.ndarray, xs: Sequence[float] | np.ndarray,
                  ys: Sequence[float] | np.ndarray,
                  colour: Sequence[int], thickness: int = 1,
                  clip: tuple[int, int, int, int] | None = None) -> None:
    """Draw a polyline of vertices (xs, ys) in px into ``img`` (H, W, 3), ``thickness`` px
    wide, clipped to ``clip`` = (x0, y0, x1, y1) (exclusive upper bounds; default the image)."""
    px, py = _polyline_pixels(np.asarray(xs, dtype=np.float64),
                              np.asarray(ys, dtype=np.float64))
    if thickness > 1:
        offsets = np.arange(thickness) - (thickness - 1) // 2
        ox, oy = np.meshgrid(offsets, offsets)
        px = (px[:, None] + ox.ravel()[None, :]).ravel()
        py = (py[:, None] + oy.ravel()[None, :]).ravel()
    x0, y0, x1, y1 = clip if clip is not None else (0, 0, img.shape[1], img.shape[0])
    keep = (px >= x0) & (px < x1) & (py >= y0) & (py < y1)
    img[py[keep], px[keep]] = colour


def fill_rect(img: np.ndarray, x0: float, y0: float, x1: float, y1: float,
              colour: Sequence[int]) -> None:
    """Fill the pixel rectangle [x0, x1) × [y0, y1) (px, clipped to the image)."""
    h, w = img.shape[:2]
    a, b = max(int(round(x0)), 0), min(int(round(x1)), w)
    c, d = max(int(round(y0)), 0), min(int(round(y1)), h)
    if a < b and c < d:
        img[c:d, a:b] = colour


def draw_hline_dashed(img: np.ndarray, y: float, x0: int, x1: int, colour: Sequence[int],
                      dash: int = 8, thickness: int = 2) -> None:
    """A horizontal dashed line at row ``y`` (px) from column x0 to x1 (exclusive)."""
    r = int(round(y))
    cols = np.arange(x0, x1)
    cols = cols[(cols - x0) % (2 * dash) < dash]
    for t in range(thickness):
        if 0 <= r + t < img.shape[0]:
            img[r + t, cols] = colour


# --- a 5 × 7 bitmap font -------------------------------------------------------------------------
_GLYPHS = {
    "0": ".###.#...##..###.#.###..##...#.###.", "1": "..#...##....#....#....#....#...###.",
    "2": ".###.#...#....#...#...#...#...#####", "3": "#####...#...#.....#.....##...#.###.",
    "4": "...#...##..#.#.#..#.#####...#....#.", "5": "######....####.....#....##...#.###.",
    "6": "..##..#...#....####.#...##...#.###.", "7": "#####....#...#...#...#....#....#...",
    "8": ".###.#...##...#.###.#...##...#.###.", "9": ".###.#...##...#.####....#...#..##..",
    "A": ".###.#...##...#######...##...##...#", "B": "####.#...##...#####.#...##...#####.",
    "C": ".###.#...##....#....#....#...#.###.", "D": "###..#..#.#...##...##...##..#.###..",
    "E": "######....#....####.#....#....#####", "F": "######....#....####.#....#....#....",
    "G": ".###.#...##....#.####...##...#.####", "H": "#...##...##...#######...##...##...#",
    "I": ".###...#....#....#....#....#...###.", "J": "..###...#....#....#....##..#..##...",
    "K": "#...##..#.#.#..##...#.#..#..#.#...#", "L": "#....#....#....#....#....#....#####",
    "M": "#...###.###.#.##.#.##...##...##...#", "N": "#...##...###..##.#.##..###...##...#",
    "O": ".###.#...##...##...##...##...#.###.", "P": "####.#...##...#####.#....#....#....",
    "Q": ".###.#...##...##...##.#.##..#..##.#", "R": "####.#...##...#####.#.#..#..#.#...#",
    "S": ".#####....#.....###.....#....#####.", "T": "#####..#....#....#....#....#....#..",
    "U": "#...##...##...##...##...##...#.###.", "V": "#...##...##...##...##...#.#.#...#..",
    "W": "#...##...##...##.#.##.#.##.#..#.#..", "X": "#...##...#.#.#...#...#.#.#...##...#",
    "Y": "#...##...#.#.#...#....#....#....#..", "Z": "#####....#...#...#...#...#....#####",
    ".": "..........................##...##..", "-": "...............#####...............",
    "+": ".......#....#..#####..#....#.......", ":": ".....##...##.........##...##.......",
    "/": ".........#...#...#...#...#.........", "|": "..#....#....#....#....#....#....#..",
    "(": "...#...#...#....#....#.....#.....#.", ")": ".#.....#.....#....#....#...#...#...",
    "=": "..........#####.....#####..........", " ": "." * 35,
    "α": "...........##.##..#.#..#.#..#..##.#", "θ": ".###.#...##...#######...##...#.###.",
    "°": ".##..#..#.#..#..##.................", "±": "..#....#..#####..#....#.....#####..",
}
_GLYPH_W, _GLYPH_H = 5, 7
_GLYPH_INDEX = {ch: i for i, ch in enumerate(_GLYPHS)}
_ATLAS = np.zeros((_GLYPH_H, len(_GLYPHS), _GLYPH_W + 1), dtype=bool)  # glyph + 1 blank column
for _ch, _i in _GLYPH_INDEX.items():
    _ATLAS[:, _i, :_GLYPH_W] = np.array([c == "#" for c in _GLYPHS[_ch]]).reshape(
        _GLYPH_H, _GLYPH_W)


@functools.lru_cache(maxsize=1024)
def text_mask(text: str, scale: int = 1) -> np.ndarray:
    """Boolean mask (7 s, 6 s · len − s) of ``text`` in the 5 × 7 font at integer ``scale`` s.
    Letters are drawn upper case; a character without a glyph raises ValueError."""
    codes = []
    for ch in text:
        code = _GLYPH_INDEX.get(ch, _GLYPH_INDEX.get(ch.upper()))
        if code is None:
            raise ValueError(f"text: no glyph for {ch!r} in {text!r}")
        codes.append(code)
    if not codes:
        return np.zeros((_GLYPH_H * scale, 0), dtype=bool)
    mask = _ATLAS[:, codes, :].reshape(_GLYPH_H, -1)[:, :-1]
    if scale > 1:
        mask = np.kron(mask, np.ones((scale, scale), dtype=bool))
    mask.setflags(write=False)
    return mask


def draw_text(img: np.ndarray, x: float, y: float, text: str, colour: Sequence[int],
              scale: int = 1, anchor: str = "left") -> None:
    """Draw ``text`` with its top at row ``y`` (px); ``anchor`` "left", "centre" or "right"
    places column ``x`` (px) at the text's left edge, middle or right edge. Clipped."""
    mask = text_mask(text, scale)
    h, w = mask.shape
    x = int(round(x)) - {"left": 0, "centre": w // 2, "right": w}[anchor]
    y = int(round(y))
    H, W = img.shape[:2]
    a, b, c, d = max(x, 0), min(x + w, W), max(y, 0), min(y + h, H)
    if a >= b or c >= d:
        return
    np.copyto(_pixels(img)[c:d, a:b], _rgb(colour).view("V3")[0],
              where=mask[c - y:d - y, a - x:b - x])


# --- the renderer --------------------------------------------------------------------------------
class SupercavRenderer:
    """Draws frames of one `SupercavDepthEnv` episode from its ``info`` dicts.

    Feed it ``reset(info)`` at each episode start and ``record(info)`` after each step (the env
    does so only when its ``render_mode`` is set); ``render()`` draws the latest state and the
    depth history. It keeps floats copied from the info dicts, never references to them.

    Args:
        params: the (nominal) vehicle; cavity, body and α_S come from it.
        k_0: trim rudder deflection, rad (eq. 15).
        target_depth: m.
        episode_time: s; the depth trace spans the episode (at most ``TRACE_WINDOW``).
        control_period: s; sizes the trace history.
        render_mode: "rgb_array" (``render()`` returns the frame) or "human" (``render()``
            shows it in a pygame window and returns None).
        render_fps: frames per second of the human window (the env's ``metadata``).
        width: frame width, px (at least 300).
        height: frame height, px (at least 200).
    """

    RENDER_MODES = ("human", "rgb_array")

    def __init__(self, params: VehicleParams, k_0: float, target_depth: float,
                 episode_time: float, control_period: float, render_mode: str = "rgb_array",
                 render_fps: float = 50.0, width: int = WIDTH, height: int = HEIGHT) -> None:
        if not isinstance(params, VehicleParams):
            raise TypeError(f"params must be a VehicleParams, got {type(params).__name__}")
        if render_mode not in self.RENDER_MODES:
            raise ValueError(f"render_mode must be one of {list(self.RENDER_MODES)}, "
                             f"got {render_mode!r}")
        for name, value in (("target_depth", target_depth), ("episode_time", episode_time),
                            ("control_period", control_period), ("render_fps", render_fps)):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        for name, value, least in (("width", width, 300), ("height", height, 200)):
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < least:
                raise ValueError(f"{name} must be an int >= {least} px, got {value!r}")
        if render_mode == "human":
            _check_human_display()
        self.params = params
        self.k_0 = float(k_0)
        self.target_depth = float(target_depth)
        self.render_mode = render_mode
        self.render_fps = float(render_fps)
        self.width, self.height = int(width), int(height)
        # s, depth-trace span: the whole episode (it ends at the first control instant at or
        # after episode_time), at most TRACE_WINDOW
        self.window_time = min(steps_for(episode_time, control_period) * control_period,
                               TRACE_WINDOW)
        self._r_n, self._r_max, self._l_c = cavity_size(params)
        self._cg = cg_from_nose(params)
        x = self._l_c * (1.0 - np.cos(np.linspace(0.0, math.pi, CAVITY_SAMPLES))) / 2.0
        r = cavity_radius(x, params)  # denser near the ends, where the outline curves most
        self._cavity_outline = (np.concatenate([x, x[::-1]]), np.concatenate([r, -r[::-1]]))
        n_hist = int(math.ceil(self.window_time / control_period)) + 3
        self._times: deque[float] = deque(maxlen=n_hist)
        self._depths: deque[float] = deque(maxlen=n_hist)
        self._last: dict[str, Any] | None = None
        self._layout()
        self._background = self._draw_background()
        self._window: Any = None
        self._clock: Any = None

    @classmethod
    def from_env(cls, env: Any, width: int = WIDTH, height: int = HEIGHT) -> SupercavRenderer:
        """The renderer of a `SupercavDepthEnv` (its nominal params, trim, task and mode)."""
        return cls(env.params, env.task.k_0, env.target_depth, env.episode_time,
                   env.control_period, env.render_mode, env.metadata["render_fps"],
                   width, height)

    # --- feeding -------------------------------------------------------------------------------
    _KEYS = ("time", "depth", "theta", "alpha", "alpha_peak", "rudder", "rudder_command",
             "termination")

    def reset(self, info: Mapping[str, Any]) -> None:
        """Start a new episode's history at the ``info`` of ``env.reset`` (checked for the keys
        ``record`` needs: a KeyError names any missing)."""
        missing = [k for k in self._KEYS if k not in info]
        if missing:
            raise KeyError(f"info is missing the key(s) {missing} the renderer needs")
        self._times.clear()
        self._depths.clear()
        self.record(info)

    def record(self, info: Mapping[str, Any]) -> None:
        """Append the state of an ``info`` dict (keys time s, depth m, theta, alpha, alpha_peak,
        rudder, rudder_command rad, termination) to the history. A shallow copy is kept (the
        values are numbers), so later changes to ``info`` do not reach the frame;
        about 1 µs, the only cost of rendering between ``render()`` calls."""
        self._last = dict(info)
        self._times.append(info["time"])
        self._depths.append(info["depth"])

    # --- output --------------------------------------------------------------------------------
    def render(self) -> np.ndarray | None:
        """The frame (H, W, 3) uint8 for "rgb_array"; for "human", show it and return None."""
        frame = self.frame()
        if self.render_mode == "human":
            self._show(frame)
            return None
        return frame

    def frame(self) -> np.ndarray:
        """Draw the latest recorded state: an (H, W, 3) uint8 array."""
        if self._last is None:
            raise RuntimeError("call env.reset() before render(): there is no state to draw")
        img = self._background.copy()
        self._draw_cavity_view(img)
        self._draw_trace(img)
        self._draw_gauges(img)
        return img

    def close(self) -> None:
        """Close the human window, if one is open."""
        if self._window is not None:
            import pygame

            pygame.display.quit()
            pygame.quit()
            self._window = None
            self._clock = None

    # --- layout and static background --------------------------------------------------------
    def _layout(self) -> None:
        w, h = self.width, self.height
        self._cav_h = int(round(0.52 * h))  # rows [0, cav_h): cavity view
        self._gauge_x = int(round(2 * w / 3))  # columns [gauge_x, w): gauges
        # cavity view: nose near the right edge, cavity tail near the left edge
        margin = 12
        self._sx = (w - 2 * margin) / (self._l_c + 0.05)  # px/m horizontally
        self._sy = self._sx * RADIAL_EXAGGERATION  # px/m vertically
        self._cg_x = w - margin - self._cg * self._sx
        self._cg_y = 0.58 * self._cav_h  # below the middle: room to see the surface above
        # depth trace plot area
        self._tx0, self._tx1 = 34, self._gauge_x - 10
        self._ty0, self._ty1 = self._cav_h + 18, h - 16
        self._d_top = -DEPTH_VIEW_ABOVE
        self._d_bot = self.target_depth + DEPTH_VIEW_BELOW_TARGET
        self._dpy = (self._ty1 - self._ty0) / (self._d_bot - self._d_top)  # px/m
        self._tpx = (self._tx1 - self._tx0) / self.window_time  # px/s
        # gauges
        self._gx0, self._gx1 = self._gauge_x + 12, w - 12
        self._alpha_span = 1.25 * self.params.alpha_limit  # rad, half-range of the α gauge
        self._ga_y = self._cav_h + 34  # α bar top
        self._gr_y = self._cav_h + 102  # rudder bar top
        self._bar_h = 16

    def _depth_row(self, depth: np.ndarray | float) -> np.ndarray | float:
        return self._ty0 + (np.asarray(depth) - self._d_top) * self._dpy

    def _alpha_col(self, alpha: float) -> float:
        a = min(max(alpha, -self._alpha_span), self._alpha_span)
        mid = (self._gx0 + self._gx1) / 2.0
        return mid + a / self._alpha_span * (self._gx1 - self._gx0) / 2.0

    def _rudder_col(self, k: float) -> float:
        auth = self.params.rudder_authority
        u = min(max((k - self.k_0) / auth, -1.0), 1.0)
        mid = (self._gx0 + self._gx1) / 2.0
        return mid + u * (self._gx1 - self._gx0) / 2.0

    def _draw_background(self) -> np.ndarray:
        w, h = self.width, self.height
        img = np.empty((h, w, 3), dtype=np.uint8)
        img[:] = PANEL
        img[:self._cav_h] = WATER
        fill_rect(img, 0, self._cav_h, w, self._cav_h + 1, INK)
        fill_rect(img, self._gauge_x, self._cav_h, self._gauge_x + 1, h, INK)
        # depth trace: sky, water, grid, surface, target, labels
        x0, x1, y0, y1 = self._tx0, self._tx1, self._ty0, self._ty1
        y_s = self._depth_row(0.0)
        fill_rect(img, x0, y0, x1, y_s, SKY)
        fill_rect(img, x0, y_s, x1, y1, TRACE_WATER)
        span = self._d_bot - self._d_top
        step = 1.0 if span <= 8 else 5.0 if span <= 40 else 10.0 ** math.ceil(math.log10(span / 8))
        d = step
        while d <= self._d_bot:
            r = self._depth_row(d)
            fill_rect(img, x0, r, x1, r + 1, GRID)
            draw_text(img, x0 - 4, r - 3, f"{d:g}", INK, anchor="right")
            d += step
        draw_text(img, x0 - 4, y_s - 3, "0", INK, anchor="right")
        fill_rect(img, x0, y_s, x1, y_s + 2, SURFACE)
        draw_hline_dashed(img, self._depth_row(self.target_depth), x0, x1, TARGET)
        draw_text(img, x0, self._cav_h + 6, "DEPTH M  AGAINST TIME S", INK)
        draw_text(img, x1, self._cav_h + 6, f"TARGET {self.target_depth:g} M", TARGET,
                  anchor="right")
        draw_polyline(img, [x0, x0, x1], [y0, y1, y1], INK)
        # gauges: static bars, ticks and labels
        gx0, gx1 = self._gx0, self._gx1
        a_s, warn = self.params.alpha_limit, ALPHA_WARN * self.params.alpha_limit
        fill_rect(img, gx0, self._ga_y, gx1, self._ga_y + self._bar_h, GAUGE_BACK)
        for a, colour, ext in ((a_s, INK, 5), (-a_s, INK, 5), (warn, ALPHA_RED, 2),
                               (-warn, ALPHA_RED, 2)):
            c = self._alpha_col(a)
            fill_rect(img, c - (1 if ext == 5 else 0), self._ga_y - ext, c + 1,
                      self._ga_y + self._bar_h + ext, colour)
        mid = (gx0 + gx1) / 2.0
        fill_rect(img, mid, self._ga_y + self._bar_h, mid + 1, self._ga_y + self._bar_h + 4, INK)
        lim = math.degrees(a_s)
        draw_text(img, self._alpha_col(-a_s), self._ga_y + self._bar_h + 7, f"-{lim:.1f}°", INK,
                  anchor="centre")
        draw_text(img, self._alpha_col(a_s), self._ga_y + self._bar_h + 7, f"+{lim:.1f}°", INK,
                  anchor="centre")
        draw_text(img, mid, self._ga_y + self._bar_h + 7, "0", INK, anchor="centre")
        fill_rect(img, gx0, self._gr_y, gx1, self._gr_y + self._bar_h, GAUGE_BACK)
        for k in (self.k_0 - self.params.rudder_authority, self.k_0,
                  self.k_0 + self.params.rudder_authority):
            c = self._rudder_col(k)
            fill_rect(img, c, self._gr_y + self._bar_h, c + 1, self._gr_y + self._bar_h + 4, INK)
            draw_text(img, min(max(c, gx0 + 10), gx1 - 10), self._gr_y + self._bar_h + 7,
                      f"{math.degrees(k):.1f}°", INK, anchor="centre")
        return img

    # --- dynamic parts ---------------------------------------------------------------------------
    def _to_screen(self, u: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Cavity-view screen (x, y) px of points u forward, w up (m) from the CG."""
        return self._cg_x + u * self._sx, self._cg_y - w * self._sy

    def _draw_cavity_view(self, img: np.ndarray) -> None:
        s = self._last
        assert s is not None
        w, h = self.width, self._cav_h
        view = img[:h]
        depth, theta, alpha = s["depth"], s["theta"], s["alpha"]
        path = theta - alpha  # Θ, flight-path angle, rad (eq. 7)
        # water surface (altitude 0) and sky above it
        surface_row = self._cg_y - depth * self._sy
        sky_rows = min(max(int(round(surface_row)), 0), h)  # rows [0, sky_rows) are above water
        if sky_rows:
            _pixels(view)[:sky_rows] = _rgb(SKY).view("V3")[0]
        # cavity: from the nose aft along the velocity
        nose = np.array([math.cos(theta), math.sin(theta)]) * self._cg
        ax = np.array([-math.cos(path), -math.sin(path)])  # aft along the cavity axis
        up = np.array([-math.sin(path), math.cos(path)])
        xx, rr = self._cavity_outline
        cu = nose[0] + xx * ax[0] + rr * up[0]
        cw = nose[1] + xx * ax[1] + rr * up[1]
        cav, cbox = polygon_mask(*self._to_screen(cu, cw), h, w)
        cav[:sky_rows] = False  # the cavity vents above the surface
        paint(view, cav, CAVITY, cbox)
        if 0 <= surface_row < h - 1:
            fill_rect(view, 0, surface_row - 1, w, surface_row + 1, SURFACE)
        target_row = self._cg_y - (depth - self.target_depth) * self._sy
        if 0 <= target_row < h - 2:
            draw_hline_dashed(view, target_row, 0, w, TARGET)
        # body: cone from the cavitator radius to the body radius, then a cylinder
        length, r_b, r_n = self.params.length, self.params.body_radius, self._r_n
        st = np.array([0.0, BODY_CONE_FRACTION * length, length])  # m aft of the nose
        rad = np.array([r_n, r_b, r_b])
        su = np.concatenate([st, st[::-1]])
        sr = np.concatenate([rad, -rad[::-1]])
        c, sn = math.cos(theta), math.sin(theta)
        bu = nose[0] - su * c - sr * sn
        bw = nose[1] - su * sn + sr * c
        body, bbox = polygon_mask(*self._to_screen(bu, bw), h, w)
        paint(view, body, BODY, bbox)
        body[bbox] &= ~cav[bbox]
        paint(view, body, WETTED, bbox)
        # head rudder: the cavitator disk, its normal turned k from the body axis (for k > 0,
        # nose-up lift, its top edge leans forward); drawn in screen space, angles exaggerated
        nx, ny = self._to_screen(np.array([nose[0]]), np.array([nose[1]]))
        body_angle = math.atan2(self._sy * sn, self._sx * c)  # screen angle, y up
        k_vis = math.atan(RADIAL_EXAGGERATION * math.tan(s["rudder"]))
        half = max(CAVITATOR_DRAW_SCALE * r_n * self._sy, 6.0)
        direction = body_angle + math.pi / 2.0 - k_vis
        dx, dy = half * math.cos(direction), -half * math.sin(direction)
        draw_polyline(view, [nx[0] - dx, nx[0] + dx], [ny[0] - dy, ny[0] + dy], CAVITATOR,
                      thickness=3)
        # labels on darkened bands, readable over water and sky
        np.right_shift(view[:15], 1, out=view[:15])
        np.right_shift(view[h - 14:], 1, out=view[h - 14:])
        draw_text(view, 6, 4, f"T {s['time']:5.2f} S   DEPTH {depth:6.3f} M   "
                  f"θ {math.degrees(theta):+5.2f}°   α {math.degrees(alpha):+5.2f}°   "
                  f"K {math.degrees(s['rudder']):+5.2f}°", WHITE)
        draw_text(view, 6, h - 11, f"CAVITY {self._l_c:.2f} M X {2 * self._r_max * 1e3:.0f} MM"
                  f"   VERTICAL X{RADIAL_EXAGGERATION:g}", WHITE)
        if s["termination"]:
            label = termination_name(s["termination"]).replace("_", " ")
            tw, th = text_mask(label, 2).shape[::-1]
            fill_rect(view, w / 2 - tw / 2 - 4, 20, w / 2 + tw / 2 + 4, 20 + th + 8, WHITE)
            draw_text(view, w / 2, 24, label, ALPHA_RED, scale=2, anchor="centre")

    def _draw_trace(self, img: np.ndarray) -> None:
        s = self._last
        assert s is not None
        t = np.fromiter(self._times, dtype=np.float64, count=len(self._times))
        d = np.fromiter(self._depths, dtype=np.float64, count=len(self._depths))
        t_left = max(0.0, s["time"] - self.window_time)
        clip = (self._tx0 + 1, self._ty0, self._tx1, self._ty1)
        xs = self._tx0 + (t - t_left) * self._tpx
        ys = np.clip(self._depth_row(d), self._ty0, self._ty1 - 1)
        draw_polyline(img, xs, ys, TRACE, thickness=2, clip=clip)
        fill_rect(img, xs[-1] - 3, ys[-1] - 3, xs[-1] + 4, ys[-1] + 4, MARKER)
        # time ticks (they scroll with the window)
        step = 1.0 if self.window_time <= 10 else 5.0
        first = math.ceil(t_left / step) * step
        tick = first
        while tick <= t_left + self.window_time + 1e-9:
            c = self._tx0 + (tick - t_left) * self._tpx
            fill_rect(img, c, self._ty1, c + 1, self._ty1 + 3, INK)
            draw_text(img, c, self._ty1 + 5, f"{tick:g}", INK, anchor="centre")
            tick += step

    def _draw_gauges(self, img: np.ndarray) -> None:
        s = self._last
        assert s is not None
        a_s = self.params.alpha_limit
        alpha = s["alpha"]
        mid = (self._gx0 + self._gx1) / 2.0
        red = abs(alpha) > ALPHA_WARN * a_s
        colour = ALPHA_RED if red else ALPHA_OK
        c = self._alpha_col(alpha)
        fill_rect(img, min(mid, c), self._ga_y + 2, max(mid, c) + 1, self._ga_y + self._bar_h - 2,
                  colour)
        peak = self._alpha_col(math.copysign(s["alpha_peak"], alpha))
        fill_rect(img, peak, self._ga_y, peak + 1, self._ga_y + self._bar_h, INK)
        x0 = self._gauge_x + 8
        draw_text(img, x0, self._ga_y - 16, f"α {math.degrees(alpha):+5.2f}°  "
                  f"|α|/αS {abs(alpha) / a_s:4.2f}", ALPHA_RED if red else INK)
        # rudder
        k, kc = s["rudder"], s["rudder_command"]
        ck, c0 = self._rudder_col(k), self._rudder_col(self.k_0)
        fill_rect(img, min(c0, ck), self._gr_y + 2, max(c0, ck) + 1,
                  self._gr_y + self._bar_h - 2, RUDDER_FILL)
        cc = int(round(self._rudder_col(kc)))
        for i in range(5):  # a small triangle above the bar at the command
            fill_rect(img, cc - i, self._gr_y - 1 - 5 + i, cc + i + 1, self._gr_y - 5 + i, INK)
        draw_text(img, x0, self._gr_y - 18, f"RUDDER K {math.degrees(k):+5.2f}°", INK)
        err = s["depth"] - self.target_depth
        draw_text(img, x0, self.height - 36, f"DEPTH ERR {err:+6.3f} M", INK)
        draw_text(img, x0, self.height - 22, f"T {s['time']:5.2f} S", INK)
        if s["termination"]:
            draw_text(img, x0 + 70, self.height - 22,
                      termination_name(s["termination"]).replace("_", " "),
                      ALPHA_RED)

    # --- human window --------------------------------------------------------------------------
    def _show(self, frame: np.ndarray) -> None:
        import pygame

        if self._window is None:
            pygame.init()
            pygame.display.init()
            pygame.display.set_caption("SupercavDepth-v0")
            self._window = pygame.display.set_mode((self.width, self.height))
            self._clock = pygame.time.Clock()
        surface = pygame.surfarray.make_surface(np.ascontiguousarray(frame.swapaxes(0, 1)))
        self._window.blit(surface, (0, 0))
        pygame.event.pump()
        pygame.display.flip()
        self._clock.tick(self.render_fps)


def _check_human_display() -> None:
    """Raise a clear error if ``render_mode="human"`` cannot open a window here."""
    from gymnasium.error import DependencyNotInstalled

    os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
    try:
        import pygame  # noqa: F401
    except ImportError:
        raise DependencyNotInstalled(
            'render_mode="human" needs pygame for its window: pip install pygame (or use '
            'render_mode="rgb_array", which needs nothing beyond numpy)') from None
    if (sys.platform.startswith("linux") and not os.environ.get("SDL_VIDEODRIVER")
            and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))):
        raise RuntimeError(
            'render_mode="human" needs a display, and neither DISPLAY nor WAYLAND_DISPLAY is set '
            '(a headless machine?); use render_mode="rgb_array" for frames, or set '
            'SDL_VIDEODRIVER=dummy to run the human mode with no window')


# --- a strip of frames from one episode ------------------------------------------------------
def episode_frames(policy: Any = None, seed: int = 0, frames: int = 5,
                   env_kwargs: Mapping[str, Any] | None = None,
                   reset_options: Mapping[str, Any] | None = None,
                   action: float | None = None, times: Sequence[float] | None = None
                   ) -> tuple[list[np.ndarray], list[float]]:
    """Frames at ``frames`` evenly spaced steps (first to last) of one seeded episode, or at
    the steps nearest to ``times``.

    Args:
        policy: anything with the stable-baselines3 ``predict`` contract on raw observations
            (a controller of ``baselines``, ``train.load_policy(spec, env)``); ignored when
            ``action`` is given.
        seed: reset seed.
        frames: number of frames (>= 1), when ``times`` is None.
        times: s, the times of the frames (each taken at the nearest step of the episode).
        env_kwargs: keyword arguments of ``gym.make("SupercavDepth-v0", ...)``.
        reset_options: ``options`` of ``reset``.
        action: a constant action for every step instead of a policy.

    Returns:
        (frames, their times in s).
    """
    if isinstance(frames, bool) or not isinstance(frames, int) or frames < 1:
        raise ValueError(f"frames must be an int >= 1, got {frames!r}")
    if policy is None and action is None:
        raise ValueError("give a policy (with a predict method) or a constant action")
    env = gym.make(ENV_ID, render_mode="rgb_array", **dict(env_kwargs or {}))
    ctrl = None if action is not None else policy
    obs, info = env.reset(seed=seed, options=None if reset_options is None else dict(reset_options))
    shots, stamps = [env.render()], [info["time"]]
    state, start, done = None, True, False
    while not done:
        if ctrl is None:
            a = np.array([action], dtype=np.float32)
        else:
            a, state = ctrl.predict(obs, state=state, episode_start=start, deterministic=True)
        start = False
        obs, _, terminated, truncated, info = env.step(a)
        done = terminated or truncated
        shots.append(env.render())
        stamps.append(info["time"])
    env.close()
    if times is None:
        pick = np.unique(np.rint(np.linspace(0, len(shots) - 1, frames)).astype(int))
    else:
        at = np.asarray(times, dtype=np.float64).reshape(-1, 1)
        if at.size == 0 or not np.all(np.isfinite(at)):
            raise ValueError(f"times must be a non-empty sequence of finite seconds, got {times!r}")
        pick = np.abs(at - np.asarray(stamps)[None, :]).argmin(axis=1)
    return [shots[i] for i in pick], [stamps[i] for i in pick]


def strip(frames: Sequence[np.ndarray], gap: int = 6) -> np.ndarray:
    """Frames side by side, ``gap`` px of white between them: (H, n W + (n − 1) gap, 3) uint8."""
    if not frames:
        raise ValueError("frames must hold at least one frame, got none")
    h = frames[0].shape[0]
    sep = np.full((h, gap, 3), 255, dtype=np.uint8)
    parts: list[np.ndarray] = []
    for f in frames:
        parts.extend([f, sep])
    return np.concatenate(parts[:-1], axis=1)
