"""How far apart two colours look, and how a line stands out from the page, measured as drawn.

- :func:`ciede2000`: the CIEDE2000 colour difference (CIE 142-2001), written as Sharma, Wu and
  Dalal (2005) give it, checked against their table of test pairs (``tests/test_palette.py``).
- :func:`srgb_to_lab`: sRGB in [0, 1] to CIELAB (D65 white).
- :func:`drawn`: the colour a line of a given opacity shows on the page's white (or any) ground;
  :func:`contrast`: the WCAG 2.1 contrast ratio of two colours (1 to 21).
- :func:`grey`: a colour as a greyscale print or screen shows it (its relative luminance).

numpy only; colours are sRGB triples in [0, 1] (or anything matplotlib's ``to_rgb`` reads).
"""
from __future__ import annotations

import numpy as np
from matplotlib.colors import to_rgb

#: The D65 white of sRGB, XYZ with Y = 1.
_WHITE = np.array([0.95047, 1.0, 1.08883])
_RGB_TO_XYZ = np.array([[0.4124564, 0.3575761, 0.1804375],
                        [0.2126729, 0.7151522, 0.0721750],
                        [0.0193339, 0.1191920, 0.9503041]])


def linear(rgb) -> np.ndarray:
    """sRGB ``(..., 3)`` in [0, 1] to linear light (IEC 61966-2-1)."""
    c = np.asarray(rgb, float)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def encode(lin) -> np.ndarray:
    """Linear light ``(..., 3)`` back to sRGB in [0, 1] (clipped)."""
    c = np.clip(np.asarray(lin, float), 0, 1)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)


def srgb_to_lab(rgb) -> np.ndarray:
    """sRGB ``(..., 3)`` in [0, 1] to CIELAB ``(..., 3)``: L* (0-100), a*, b* (D65)."""
    xyz = linear(rgb) @ _RGB_TO_XYZ.T / _WHITE
    f = np.where(xyz > (6 / 29) ** 3, np.cbrt(xyz), xyz / (3 * (6 / 29) ** 2) + 4 / 29)
    return np.stack([116 * f[..., 1] - 16, 500 * (f[..., 0] - f[..., 1]), 200 * (f[..., 1] - f[..., 2])], axis=-1)


def ciede2000(lab1, lab2) -> np.ndarray:
    """CIEDE2000 difference of CIELAB colours ``(..., 3)`` and ``(..., 3)`` (kL = kC = kH = 1); shape ``(...)``.

    As in Sharma, Wu and Dalal, "The CIEDE2000 color-difference formula: implementation notes,
    supplementary test data, and mathematical observations", Color Res. Appl. 30 (2005) 21-30.
    """
    L1, a1, b1 = np.moveaxis(np.asarray(lab1, float), -1, 0)
    L2, a2, b2 = np.moveaxis(np.asarray(lab2, float), -1, 0)
    c_mean = (np.hypot(a1, b1) + np.hypot(a2, b2)) / 2
    g = 0.5 * (1 - np.sqrt(c_mean ** 7 / (c_mean ** 7 + 25.0 ** 7)))
    a1p, a2p = (1 + g) * a1, (1 + g) * a2
    c1p, c2p = np.hypot(a1p, b1), np.hypot(a2p, b2)
    h1p = np.degrees(np.arctan2(b1, a1p)) % 360
    h2p = np.degrees(np.arctan2(b2, a2p)) % 360
    dL, dC = L2 - L1, c2p - c1p
    dh = h2p - h1p
    dh = np.where(dh > 180, dh - 360, np.where(dh < -180, dh + 360, dh))
    dh = np.where(c1p * c2p == 0, 0.0, dh)
    dH = 2 * np.sqrt(c1p * c2p) * np.sin(np.radians(dh / 2))
    L_mean, c_mean_p = (L1 + L2) / 2, (c1p + c2p) / 2
    h_sum = h1p + h2p
    h_mean = np.where(np.abs(h1p - h2p) <= 180, h_sum / 2, np.where(h_sum < 360, (h_sum + 360) / 2, (h_sum - 360) / 2))
    h_mean = np.where(c1p * c2p == 0, h_sum, h_mean)
    t = (1 - 0.17 * np.cos(np.radians(h_mean - 30)) + 0.24 * np.cos(np.radians(2 * h_mean))
         + 0.32 * np.cos(np.radians(3 * h_mean + 6)) - 0.20 * np.cos(np.radians(4 * h_mean - 63)))
    d_theta = 30 * np.exp(-(((h_mean - 275) / 25) ** 2))
    r_c = 2 * np.sqrt(c_mean_p ** 7 / (c_mean_p ** 7 + 25.0 ** 7))
    s_l = 1 + 0.015 * (L_mean - 50) ** 2 / np.sqrt(20 + (L_mean - 50) ** 2)
    s_c = 1 + 0.045 * c_mean_p
    s_h = 1 + 0.015 * c_mean_p * t
    r_t = -np.sin(np.radians(2 * d_theta)) * r_c
    return np.sqrt((dL / s_l) ** 2 + (dC / s_c) ** 2 + (dH / s_h) ** 2 + r_t * (dC / s_c) * (dH / s_h))


def delta_e(rgb1, rgb2) -> np.ndarray:
    """CIEDE2000 difference of two sRGB colours (``(..., 3)`` in [0, 1])."""
    return ciede2000(srgb_to_lab(rgb1), srgb_to_lab(rgb2))


def drawn(color, opacity: float = 1.0, ground="white") -> np.ndarray:
    """The sRGB colour a line of ``color`` at ``opacity`` shows over ``ground`` (matplotlib blends in sRGB)."""
    return opacity * np.array(to_rgb(color)) + (1 - opacity) * np.array(to_rgb(ground))


def luminance(color) -> float:
    """WCAG relative luminance of a colour (0 black to 1 white)."""
    return float(linear(np.array(to_rgb(color))) @ [0.2126, 0.7152, 0.0722])


def contrast(fg, bg="white") -> float:
    """WCAG 2.1 contrast ratio of two colours (1 to 21)."""
    a, b = sorted((luminance(fg), luminance(bg)), reverse=True)
    return (a + 0.05) / (b + 0.05)


def grey(color) -> np.ndarray:
    """The sRGB grey of the same relative luminance: ``color`` printed or shown in greyscale."""
    return np.repeat(encode(luminance(color)), 3)
