"""The 3D scene of a map for the ray tracer: PLY meshes written with numpy, and a Mitsuba XML.

Notes
-----
The map's plane becomes the floor (z = 0) of a building:

- a floor, one rectangle over the boundary's bounds (plus a wall thickness on each side),
  always concrete;
- the boundary walls, one vertical rectangle per boundary edge, from the floor to
  ``walls.height_m``;
- the obstacles (their union, so overlapping obstacles give no inner faces), one vertical
  rectangle per edge up to ``obstacle_height_m`` and a flat top.

The walls and obstacles are of ``walls.material``.  Each surface is one sheet of triangles;
the ray tracer treats it as a slab ``walls.thickness_m`` thick (Sionna RT's radio-material
``thickness``), which is how it computes reflection and transmission, so a wall is not
modelled as two faces.  There is no ceiling.

The ITU-R P.2040 materials are defined from 1 GHz (most) up; below their range the scene
declares a plain radio material whose permittivity and conductivity are the ITU formula's
``ε_r = a·f^b``, ``σ = c·f^d`` (f in GHz) extrapolated to the frequency, and says so in its
notes.

Nothing here imports the ray tracer: the files can be written and checked without it.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from geometry import Map
from geometry.atomic import atomic_write_text
from geometry.errors import InputError, describe
from geometry.maps.structure import DEFAULT_OBSTACLE_HEIGHT_M, DEFAULT_WALLS, Walls

from .checks import finite_number

__all__ = ["ITU_MATERIALS", "Mesh", "SceneFiles", "extrude_rings", "floor_mesh",
           "material_id", "material_properties", "read_ply", "scene_meshes", "write_ply", "write_scene"]

#: ITU-R P.2040-3 Table 3: ``(a, b, c, d, f_low_GHz, f_high_GHz)`` of
#: ``ε_r = a·f^b`` and ``σ = c·f^d`` (S/m), f in GHz.
ITU_MATERIALS = {
    "vacuum": (1.0, 0.0, 0.0, 0.0, 0.001, 100.0),
    "concrete": (5.24, 0.0, 0.0462, 0.7822, 1.0, 100.0),
    "brick": (3.91, 0.0, 0.0238, 0.16, 1.0, 40.0),
    "plasterboard": (2.73, 0.0, 0.0085, 0.9395, 1.0, 100.0),
    "wood": (1.99, 0.0, 0.0047, 1.0718, 0.001, 100.0),
    "glass": (6.31, 0.0, 0.0036, 1.3394, 0.1, 100.0),
    "ceiling_board": (1.48, 0.0, 0.0011, 1.0750, 1.0, 100.0),
    "chipboard": (2.58, 0.0, 0.0217, 0.7800, 1.0, 100.0),
    "plywood": (2.71, 0.0, 0.33, 0.0, 1.0, 40.0),
    "marble": (7.074, 0.0, 0.0055, 0.9262, 1.0, 60.0),
    "floorboard": (3.66, 0.0, 0.0044, 1.3515, 50.0, 100.0),
    "metal": (1.0, 0.0, 1e7, 0.0, 1.0, 100.0),
    "very_dry_ground": (3.0, 0.0, 0.00015, 2.52, 1.0, 10.0),
    "medium_dry_ground": (15.0, -0.1, 0.035, 1.63, 1.0, 10.0),
    "wet_ground": (30.0, -0.4, 0.15, 1.30, 1.0, 10.0),
}

FLOOR_MATERIAL = "concrete"


@dataclass(frozen=True)
class Mesh:
    """A triangle mesh: ``vertices`` (n, 3) float metres, ``faces`` (m, 3) int indices."""

    vertices: np.ndarray
    faces: np.ndarray


@dataclass(frozen=True)
class SceneFiles:
    """What :func:`write_scene` wrote.

    Attributes
    ----------
    xml
        The Mitsuba scene file, which names the meshes by paths relative to it.
    meshes
        Mesh name -> PLY file.
    notes
        What the builder chose that the caller should know (a material outside its ITU
        frequency range), one line each.
    """

    xml: Path
    meshes: dict[str, Path]
    notes: tuple[str, ...]


# --------------------------------------------------------------------------- meshes


def _rings(geom: Polygon | MultiPolygon) -> list[np.ndarray]:
    """Every ring (exteriors and holes) of ``geom``, unclosed (k, 2) arrays."""
    parts = geom.geoms if isinstance(geom, MultiPolygon) else [geom]
    rings = []
    for part in parts:
        for ring in (part.exterior, *part.interiors):
            rings.append(np.asarray(ring.coords, dtype=float)[:-1, :2])
    return rings


def extrude_rings(rings: list[np.ndarray], height_m: float) -> Mesh:
    """Vertical rectangles (two triangles each) on every edge of ``rings``, z in [0, height].

    Examples
    --------
    >>> m = extrude_rings([np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])], 2.0)
    >>> m.vertices.shape, m.faces.shape
    ((12, 3), (6, 3))
    """
    verts, faces = [], []
    base = 0
    for ring in rings:
        a = np.asarray(ring, dtype=float)
        b = np.roll(a, -1, axis=0)
        k = len(a)
        zero, top = np.zeros(k), np.full(k, float(height_m))
        # Per edge: a0, b0, b1, a1 (bottom two, then top two).
        quad = np.stack([np.c_[a, zero], np.c_[b, zero], np.c_[b, top], np.c_[a, top]], axis=1)
        verts.append(quad.reshape(-1, 3))
        idx = base + 4 * np.arange(k)[:, None]
        faces.append(np.concatenate([idx + [0, 1, 2], idx + [0, 2, 3]]))
        base += 4 * k
    if not verts:
        return Mesh(np.empty((0, 3)), np.empty((0, 3), dtype=np.int64))
    return Mesh(np.concatenate(verts), np.concatenate(faces).astype(np.int64))


def _triangles(poly: Polygon) -> list[np.ndarray]:
    """Triangles (3, 2) covering ``poly``."""
    if hasattr(shapely, "constrained_delaunay_triangles"):  # shapely >= 2.1
        tris = shapely.constrained_delaunay_triangles(poly).geoms
    else:
        # A plain Delaunay triangulation of the vertices, keeping the triangles inside: exact
        # for a convex polygon, a close cover of a mildly concave one.
        tris = [t for t in shapely.delaunay_triangles(poly).geoms
                if poly.contains(t.representative_point())]
    return [np.asarray(t.exterior.coords, dtype=float)[:3, :2] for t in tris]


def _cap(geom: Polygon | MultiPolygon, z: float) -> Mesh:
    parts = geom.geoms if isinstance(geom, MultiPolygon) else [geom]
    tris = [t for part in parts for t in _triangles(part)]
    if not tris:
        return Mesh(np.empty((0, 3)), np.empty((0, 3), dtype=np.int64))
    xy = np.concatenate(tris)
    verts = np.c_[xy, np.full(len(xy), z)]
    return Mesh(verts, np.arange(len(xy), dtype=np.int64).reshape(-1, 3))


def _join(meshes: list[Mesh]) -> Mesh:
    verts, faces, base = [], [], 0
    for m in meshes:
        verts.append(m.vertices)
        faces.append(m.faces + base)
        base += len(m.vertices)
    return Mesh(np.concatenate(verts), np.concatenate(faces))


def floor_mesh(world: Map, margin_m: float) -> Mesh:
    """The floor: one rectangle (two triangles, normal +z) over the map's bounds + margin."""
    x0, y0, x1, y1 = world.bounds
    x0, y0, x1, y1 = x0 - margin_m, y0 - margin_m, x1 + margin_m, y1 + margin_m
    verts = np.array([[x0, y0, 0.0], [x1, y0, 0.0], [x1, y1, 0.0], [x0, y1, 0.0]])
    return Mesh(verts, np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int64))


def scene_meshes(world: Map) -> dict[str, Mesh]:
    """The scene's meshes: ``floor``, ``walls`` and (when the map has obstacles) ``obstacles``.

    Examples
    --------
    >>> from geometry import map_from_polygons
    >>> room = map_from_polygons([(0, 0), (4, 0), (4, 3), (0, 3)], [[(1, 1), (2, 1), (2, 2)]])
    >>> {k: v.faces.shape[0] for k, v in scene_meshes(room).items()}
    {'floor': 2, 'walls': 8, 'obstacles': 7}
    """
    walls = world.walls or DEFAULT_WALLS
    height = (world.obstacle_height_m if world.obstacle_height_m is not None
              else DEFAULT_OBSTACLE_HEIGHT_M)
    out = {"floor": floor_mesh(world, walls.thickness_m),
           "walls": extrude_rings(_rings(world.boundary), walls.height_m)}
    if world.obstacles:
        union = shapely.union_all(list(world.obstacles))
        union = union if isinstance(union, (Polygon, MultiPolygon)) else MultiPolygon(
            [g for g in union.geoms if isinstance(g, Polygon)])
        out["obstacles"] = _join([extrude_rings(_rings(union), height), _cap(union, height)])
    return out


# --------------------------------------------------------------------------- PLY


def write_ply(mesh: Mesh, path: str | os.PathLike[str]) -> Path:
    """Write ``mesh`` as a binary little-endian PLY (float32 x, y, z; uchar/int faces)."""
    v = np.ascontiguousarray(mesh.vertices, dtype="<f4")
    f = np.asarray(mesh.faces)
    rec = np.empty(len(f), dtype=[("n", "u1"), ("i", "<i4", (3,))])
    rec["n"] = 3
    rec["i"] = f
    header = ("ply\nformat binary_little_endian 1.0\ncomment emitter-patrol scene\n"
              f"element vertex {len(v)}\nproperty float x\nproperty float y\nproperty float z\n"
              f"element face {len(f)}\nproperty list uchar int vertex_indices\nend_header\n")
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_bytes(header.encode("ascii") + v.tobytes() + rec.tobytes())
    os.replace(tmp, out)
    return out


def read_ply(path: str | os.PathLike[str]) -> Mesh:
    """Read a PLY written by :func:`write_ply` (for checks; not a general reader)."""
    data = Path(path).read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    counts = {ln.split()[1]: int(ln.split()[2]) for ln in header if ln.startswith("element")}
    nv, nf = counts["vertex"], counts["face"]
    v = np.frombuffer(data, dtype="<f4", count=3 * nv, offset=end).reshape(nv, 3)
    rec = np.frombuffer(data, dtype=[("n", "u1"), ("i", "<i4", (3,))], count=nf,
                        offset=end + 12 * nv)
    return Mesh(v.astype(float), rec["i"].astype(np.int64))


# --------------------------------------------------------------------------- XML


def material_properties(material: str, freq_hz: float) -> tuple[float, float, bool]:
    """``(relative permittivity, conductivity S/m, inside the ITU range)`` of a material.

    Examples
    --------
    >>> eps, sigma, inside = material_properties("concrete", 1.4e9)
    >>> round(eps, 2), round(sigma, 4), inside
    (5.24, 0.0601, True)
    >>> material_properties("concrete", 433e6)[2]
    False
    """
    if material not in ITU_MATERIALS:
        raise InputError("material_properties", "material",
                         "one of " + ", ".join(ITU_MATERIALS), describe(material))
    f = finite_number("material_properties", "freq_hz", freq_hz, low=0.0, strict=True) / 1e9
    a, b, c, d, lo, hi = ITU_MATERIALS[material]
    return a * f ** b, c * f ** d, lo <= f <= hi


def material_id(material: str, freq_hz: float, by_value: bool = False) -> str:
    """The id of a material's ``<bsdf>``: ``mat-itu_NAME`` for an ITU material Sionna
    evaluates itself, ``mat-NAME-values`` for one declared by its values (Sionna reserves
    the bare ITU names)."""
    if not by_value and material_properties(material, freq_hz)[2]:
        return f"mat-itu_{material}"
    return f"mat-{material}-values"


def _bsdf(material: str, thickness_m: float, freq_hz: float,
          by_value: bool) -> tuple[str, str | None]:
    """The ``<bsdf>`` element of one radio material, and a note when it is extrapolated."""
    eps, sigma, inside = material_properties(material, freq_hz)
    name = material_id(material, freq_hz, by_value)
    if inside and not by_value:
        return (f'  <bsdf type="itu-radio-material" id={quoteattr(name)}>\n'
                f'    <string name="type" value={quoteattr(material)}/>\n'
                f'    <float name="thickness" value="{thickness_m!r}"/>\n'
                '  </bsdf>\n'), None
    lo, hi = ITU_MATERIALS[material][4:]
    note = None if inside else (f"{material} is defined by ITU-R P.2040 for {lo:g}-{hi:g} GHz; at "
            f"{freq_hz / 1e9:g} GHz the scene uses its formula extrapolated: "
            f"relative permittivity {eps:.3g}, conductivity {sigma:.3g} S/m")
    return (f'  <bsdf type="radio-material" id={quoteattr(name)}>\n'
            f'    <float name="relative_permittivity" value="{eps!r}"/>\n'
            f'    <float name="conductivity" value="{sigma!r}"/>\n'
            f'    <float name="thickness" value="{thickness_m!r}"/>\n'
            '  </bsdf>\n'), note


def write_scene(world: Map, folder: str | os.PathLike[str], *, freq_hz: float,
                by_value: bool = False) -> SceneFiles:
    """Write the scene of ``world`` (see the module notes) into ``folder``.

    Parameters
    ----------
    world
        The map; its ``walls`` and ``obstacle_height_m`` (or the defaults) give the 3D.
    folder
        Created if needed; receives ``scene.xml`` and ``meshes/*.ply``.
    freq_hz
        The carrier frequency, which decides whether the ITU materials apply as they are.
    by_value
        Declare every material by its permittivity and conductivity at ``freq_hz`` (the
        ITU formula's values), even inside its ITU range: a tracer that changes frequency
        then sets them itself (:meth:`studies.sim.raytrace.RayTracer.arrivals`).

    Returns
    -------
    SceneFiles
        The XML, the meshes and the builder's notes.
    """
    root = Path(folder)
    walls: Walls = world.walls or DEFAULT_WALLS
    meshes = scene_meshes(world)
    materials = {"floor": FLOOR_MATERIAL, "walls": walls.material, "obstacles": walls.material}
    # The floor is a slab as thick as the walls too: thick enough to reflect like a floor.
    bsdfs: dict[str, str] = {}
    notes: list[str] = []
    for mat in sorted(set(materials[k] for k in meshes)):
        text, note = _bsdf(mat, walls.thickness_m, freq_hz, by_value)
        bsdfs[mat] = text
        if note is not None:
            notes.append(note)
    paths = {name: write_ply(mesh, root / "meshes" / f"{name}.ply")
             for name, mesh in meshes.items()}
    shapes = "".join(
        f'  <shape type="ply" id={quoteattr(f"mesh-{name}")}>\n'
        f'    <string name="filename" value={quoteattr(f"meshes/{name}.ply")}/>\n'
        '    <boolean name="face_normals" value="true"/>\n'
        f'    <ref id={quoteattr(material_id(materials[name], freq_hz, by_value))} '
        'name="bsdf"/>\n'
        '  </shape>\n' for name in meshes)
    xml = ('<scene version="2.1.0">\n' + "".join(bsdfs[m] for m in sorted(bsdfs))
           + shapes + '</scene>\n')
    xml_path = atomic_write_text(root / "scene.xml", xml)
    return SceneFiles(xml=xml_path, meshes=paths, notes=tuple(notes))
