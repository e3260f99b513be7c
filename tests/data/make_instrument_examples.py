"""Write the small instrument topography examples (Wyko OPD, X3P) used by the reader tests.

Run from this folder: ``python make_instrument_examples.py``. The OPD file follows the Vision
block layout (a directory of 24-byte block headers, then the payloads; heights are
``raw * Wavelength / Mult`` in nm, pixel size in mm, 1e38 marks a missing point); the X3P file is
written by SurfaceTopography. Both hold the same 12 x 10 surface: height in um is
``2 sin(2 pi i / 12) + 0.1 j`` at column i, row j, with the point (i=3, j=4) missing.
"""

import struct
from pathlib import Path

import numpy as np

NX, NY, PIXEL_MM = 12, 10, 0.0025  # 2.5 um spacing
HERE = Path(__file__).parent


def surface_um() -> np.ndarray:
    i, j = np.meshgrid(np.arange(NX), np.arange(NY))
    h = 2 * np.sin(2 * np.pi * i / NX) + 0.1 * j
    h[4, 3] = np.nan
    return h  # rows along y, columns along x


def write_opd(path: Path) -> None:
    wavelength_nm, mult = 632.8, 1.0
    raw = surface_um() * 1000.0 / wavelength_nm * mult  # in units of the wavelength
    raw = np.where(np.isnan(raw), 1e38, raw).astype("<f4")
    # the file stores x first and y flipped (as the readers undo)
    array = np.flip(raw, axis=0).T.copy()
    blocks = [
        ("RAW_DATA", 3, struct.pack("<HHH", NX, NY, 4) + array.tobytes()),
        ("Wavelength", 7, struct.pack("<f", wavelength_nm)),
        ("Mult", 6, struct.pack("<h", int(mult))),
        ("Aspect", 7, struct.pack("<f", 1.0)),
        ("Pixel_size", 7, struct.pack("<f", PIXEL_MM)),
        ("Title", 5, b"bronze_normal example\x00"),
    ]
    directory = struct.pack("<16shlH", b"Directory", 1, 24 * (len(blocks) + 1), 0)
    for name, type_, payload in blocks:
        directory += struct.pack("<16shlH", name.encode(), type_, len(payload), 0)
    path.write_bytes(b"\x01\x00" + directory + b"".join(p for _, _, p in blocks))


def write_x3p(path: Path) -> None:
    from SurfaceTopography import Topography

    h = surface_um().T  # SurfaceTopography indexes heights[x, y]
    topo = Topography(np.ma.masked_invalid(h), (NX * PIXEL_MM * 1000, NY * PIXEL_MM * 1000),
                      unit="µm", info={"instrument": {"name": "example profiler"}})
    topo.to_x3p(str(path))


if __name__ == "__main__":
    write_opd(HERE / "topography.opd")
    write_x3p(HERE / "topography.x3p")
