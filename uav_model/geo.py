"""Local ENU map frame <-> geodetic coordinates, by the WGS84 tangent plane at the map origin.

Over a city-sized map (a few km) the flat-Earth error of this approximation is millimetres, far below
the 3 m GPS noise.
"""
from __future__ import annotations

import numpy as np

WGS84_A = 6378137.0
WGS84_E2 = 6.69437999014e-3


def _radii(lat0_deg: float) -> tuple[float, float]:
    lat = np.deg2rad(lat0_deg)
    s2 = np.sin(lat) ** 2
    meridian = WGS84_A * (1 - WGS84_E2) / (1 - WGS84_E2 * s2) ** 1.5
    normal = WGS84_A / np.sqrt(1 - WGS84_E2 * s2)
    return meridian, normal * np.cos(lat)


def enu_to_geodetic(enu: np.ndarray, origin: tuple[float, float, float]) -> np.ndarray:
    """ENU [m] (..., 3) to latitude, longitude [deg], altitude [m]."""
    m, p = _radii(origin[0])
    enu = np.asarray(enu, dtype=float)
    return np.stack([origin[0] + np.rad2deg(enu[..., 1] / m), origin[1] + np.rad2deg(enu[..., 0] / p),
                     origin[2] + enu[..., 2]], axis=-1)


def geodetic_to_enu(lla: np.ndarray, origin: tuple[float, float, float]) -> np.ndarray:
    """Latitude, longitude [deg], altitude [m] (..., 3) to ENU [m]."""
    m, p = _radii(origin[0])
    lla = np.asarray(lla, dtype=float)
    return np.stack([np.deg2rad(lla[..., 1] - origin[1]) * p, np.deg2rad(lla[..., 0] - origin[0]) * m,
                     lla[..., 2] - origin[2]], axis=-1)
