"""A minimal VTK writer for ParaView: polylines as XML PolyData (``.vtp``, ASCII) and a ``.pvd`` collection
of them with their times.

The frames are XML and not legacy ``.vtk`` files because ParaView's PVD reader opens only the XML
formats.  The writer is our own, some forty lines: meshio would be a dependency for writing a polyline,
and its time series go through XDMF and HDF5 (h5py).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

HEADER = '<?xml version="1.0"?>\n<VTKFile type="{}" version="0.1" byte_order="LittleEndian">\n'


def _array(name: str, values, kind: str = "Float64", components: int = 1) -> str:
    fmt = "{:d}" if kind.startswith("Int") else "{:.12g}"
    body = " ".join(fmt.format(v) for v in np.ravel(values).tolist())
    return (
        f'        <DataArray type="{kind}" Name={quoteattr(name)} NumberOfComponents="{components}" '
        f'format="ascii">{body}</DataArray>\n'
    )


def write_polylines(path: Path, lines: Sequence[np.ndarray], point_data: Mapping[str, Sequence[np.ndarray]]) -> Path:
    """``path`` (.vtp): one polyline per array of ``lines`` (each (n_i, 3) points, in order), a cell
    scalar ``member`` (the polyline's index) and the point data: per name, one array per line, (n_i,) or
    (n_i, 3)."""
    if not lines:
        raise ValueError("lines: need at least one polyline")
    pts = np.vstack([np.asarray(p, dtype=float).reshape(-1, 3) for p in lines])
    sizes = np.array([len(p) for p in lines])
    if np.any(sizes < 2):
        raise ValueError("lines: a polyline needs at least two points")
    data = []
    for name, arrays in point_data.items():
        values = np.concatenate(
            [np.asarray(a, dtype=float).reshape(len(p), -1) for a, p in zip(arrays, lines, strict=True)]
        )
        data.append(_array(name, values, components=values.shape[1]))
    vectors = next((n for n, a in point_data.items() if np.asarray(a[0]).ndim == 2), "")
    text = (
        HEADER.format("PolyData") + "  <PolyData>\n"
        f'    <Piece NumberOfPoints="{len(pts)}" NumberOfVerts="0" NumberOfLines="{len(lines)}" '
        'NumberOfStrips="0" NumberOfPolys="0">\n'
        "      <Points>\n" + _array("position", pts, components=3) + "      </Points>\n"
        "      <Lines>\n"
        + _array("connectivity", np.arange(len(pts)), "Int32")
        + _array("offsets", np.cumsum(sizes), "Int32")
        + "      </Lines>\n"
        '      <CellData Scalars="member">\n' + _array("member", np.arange(len(lines)), "Int32") + "      </CellData>\n"
        f"      <PointData Vectors={quoteattr(vectors)}>\n" + "".join(data) + "      </PointData>\n"
        "    </Piece>\n  </PolyData>\n</VTKFile>\n"
    )
    Path(path).write_text(text)
    return Path(path)


def write_collection(path: Path, entries: Sequence[tuple[float, str]]) -> Path:
    """``path`` (.pvd): the data sets (time, file relative to the .pvd's folder), in order."""
    rows = "".join(
        f'    <DataSet timestep="{float(t):.12g}" group="" part="0" file={quoteattr(f)}/>\n' for t, f in entries
    )
    Path(path).write_text(HEADER.format("Collection") + "  <Collection>\n" + rows + "  </Collection>\n</VTKFile>\n")
    return Path(path)
