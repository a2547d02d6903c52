"""Hydrostatics of a triangulated hull (STL) with the trimesh library: the mesh path,
checked against the offsets path. Needs the ``mesh`` extra (trimesh, shapely, mapbox-earcut).

Same frame and signs as ``shiproll.models.hydrostatics``; the immersed part is the mesh clipped by
the plane n . (p - p0) = 0, n = (-sin theta, sin phi cos theta, cos phi cos theta), capped by the
library, whose volume and centroid are exact for the triangulated surface. Calm water only.
"""

import numpy as np

from shiproll.descriptions._input_files import check_input_file
from shiproll.errors import ShiprollInputError
from shiproll.models.hydrostatics import Immersion


def _trimesh():
    try:
        import trimesh
    except ImportError:
        raise ShiprollInputError("the mesh path needs the 'mesh' extra: pip install 'shiproll[mesh]'") from None
    return trimesh


class MeshGeometry:
    """A closed hull surface, with the interface of ``HullGeometry`` for calm water."""

    def __init__(self, vertices, faces, name: str = "mesh"):
        trimesh = _trimesh()
        # no processing: zero-area triangles (flat-bottom keel strips) are kept, they close the surface
        mesh = trimesh.Trimesh(vertices=np.asarray(vertices, float), faces=np.asarray(faces), process=False)
        mesh.merge_vertices()
        mesh.remove_unreferenced_vertices()
        if not mesh.is_watertight:
            raise ShiprollInputError(f"{name}: the mesh is not closed (watertight); hydrostatics need a closed hull")
        if mesh.volume < 0:
            mesh.invert()
        self.mesh = mesh
        self.name = name
        lo, hi = mesh.bounds
        self.bottom, self.depth, self.length = float(lo[2]), float(hi[2]), float(hi[0] - lo[0])
        self.x = None  # no stations: waves are not supported on the mesh path

    @property
    def keel(self) -> float:
        """Height of the mesh's lowest point above the baseline [m]."""
        return self.bottom

    @property
    def volume_to_deck(self) -> float:
        """The closed hull's volume [m^3]: what it displaces immersed to its deck."""
        return float(abs(self.mesh.volume))

    @classmethod
    def from_file(cls, path):
        trimesh = _trimesh()
        path = check_input_file(path)
        try:
            mesh = trimesh.load(path, force="mesh")
        except Exception as exc:  # the library raises many kinds for a bad file
            raise ShiprollInputError(f"{path}: not a readable mesh: {exc}") from None
        return cls(mesh.vertices, mesh.faces, name=str(path))

    def immersion(self, level, heel: float = 0.0, trim: float = 0.0, x_ref: float = 0.0) -> Immersion:
        if np.ndim(level) != 0:
            raise ShiprollInputError("the mesh path handles calm water only (a flat water surface)")
        trimesh = _trimesh()
        n = np.array([-np.sin(trim), np.sin(heel) * np.cos(trim), np.cos(heel) * np.cos(trim)])
        origin = np.array([x_ref, 0.0, 0.0]) + float(level) * n
        lo, hi = self.mesh.bounds
        corners = np.array([[a, b, c] for a in (lo[0], hi[0]) for b in (lo[1], hi[1]) for c in (lo[2], hi[2])])
        side = (corners - origin) @ n
        if np.all(side <= 0):
            return Immersion(float(self.mesh.volume), np.asarray(self.mesh.center_mass, float))
        if np.all(side >= 0):
            return Immersion(0.0, np.zeros(3))
        part = trimesh.intersections.slice_mesh_plane(self.mesh, plane_normal=-n, plane_origin=origin, cap=True)
        if part is None or len(part.faces) == 0 or part.volume <= 0:
            return Immersion(0.0, np.zeros(3))
        return Immersion(float(part.volume), np.asarray(part.center_mass, float))

    def waterplane(self, draft: float, trim: float = 0.0, x_ref: float = 0.0):
        """Upright waterplane at ``draft`` from the mesh section: area, x_F, I_T, I_L (about x_F)."""
        if trim:
            raise ShiprollInputError(f"{self.name}: a given trim is supported on the offsets path only")
        section = self.mesh.section(plane_origin=[0, 0, draft], plane_normal=[0, 0, 1])
        if section is None:
            return 0.0, np.nan, 0.0, 0.0
        area = mx = iyy = ixx = 0.0
        for ring in section.discrete:
            x, y = ring[:, 0], ring[:, 1]
            x1, y1 = np.roll(x, -1), np.roll(y, -1)
            cross = x * y1 - x1 * y
            area += 0.5 * cross.sum()
            mx += ((x + x1) * cross).sum() / 6
            iyy += ((y**2 + y * y1 + y1**2) * cross).sum() / 12  # integral of y^2 dA
            ixx += ((x**2 + x * x1 + x1**2) * cross).sum() / 12  # integral of x^2 dA
        sign = 1.0 if area >= 0 else -1.0
        area, mx, iyy, ixx = sign * area, sign * mx, sign * iyy, sign * ixx
        x_f = mx / area
        return float(area), float(x_f), float(iyy), float(ixx - area * x_f**2)
