"""Ray-traced propagation (Sionna RT) in the 3D scene of a map: the multipath validation model.

Notes
-----
:class:`RayTracer` loads the scene of :func:`studies.sim.scene.write_scene` once, then
solves the paths from one emitter to every receiver position of a log at once (in blocks
of ``RayTraceOptions.block`` receivers, reused from block to block), with isotropic,
vertically polarised antennas at both ends.  The carrier phase that Sionna's ``paths.a``
leaves out is put back from the delays, and the model's antenna pattern is applied from
each path's azimuth of arrival (:mod:`studies.sim.multipath`), so one solve serves every
heading and antenna.  The emitter stands ``emitter_height_m`` above the floor and the
robots' antennas ``antenna_height_m``.

It needs the ``[raytrace]`` extra and a system libLLVM >= 17
(:mod:`studies.sim.raytrace_env`); building a :class:`RayTracer` without them raises one
:class:`~geometry.errors.InputError` of the ``propagation`` keyword.  The Friis model
(:func:`studies.sim.rf.received_power_dbm`) needs none of it.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from typing import Any

import numpy as np

from geometry import Map
from geometry.errors import InputError, describe
from geometry.maps.structure import DEFAULT_WALLS

from .checks import finite_number
from .multipath import coherent_power_dbm, phased
from .raytrace_env import VARIANT, require_raytrace
from .scene import FLOOR_MATERIAL, material_id, material_properties, write_scene

__all__ = ["Arrivals", "RayTraceOptions", "RayTracer"]


@dataclass(frozen=True)
class RayTraceOptions:
    """How the ray tracer solves.

    Attributes
    ----------
    max_depth
        Most interactions (reflections, transmissions) along a path, integer >= 0; 0 is the
        line of sight alone.
    samples_per_src
        Rays shot from the emitter, integer >= 1.
    emitter_height_m, antenna_height_m
        Heights above the floor, metres, > 0.
    reflection, refraction
        Specular reflection and transmission through walls on or off.
    seed
        Seed of the ray sampling, integer >= 0 (the solver is deterministic for a seed).
    block
        Receivers per solve, integer >= 1 (memory grows with it).

    Examples
    --------
    >>> RayTraceOptions().max_depth
    2
    >>> RayTraceOptions(max_depth=-1)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    geometry.errors.InputError: RayTraceOptions: max_depth: expected an integer >= 0, found -1
    """

    max_depth: int = 2
    samples_per_src: int = 10_000
    emitter_height_m: float = 1.0
    antenna_height_m: float = 0.3
    reflection: bool = True
    refraction: bool = True
    seed: int = 0
    block: int = 2000

    def __post_init__(self) -> None:
        o = "RayTraceOptions"
        for name, low in (("max_depth", 0), ("samples_per_src", 1), ("seed", 0), ("block", 1)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < low:
                raise InputError(o, name, f"an integer >= {low}", describe(v))
            object.__setattr__(self, name, int(v))
        for name in ("emitter_height_m", "antenna_height_m"):
            object.__setattr__(self, name, finite_number(o, name, getattr(self, name),
                                                         low=0.0, strict=True))


@dataclass(frozen=True)
class Arrivals:
    """The paths from one emitter to each of ``n`` receiver positions.

    Attributes
    ----------
    xy
        ``(n, 2)`` receiver positions, metres, map frame.
    amplitude
        ``(n, p)`` complex amplitudes with the carrier phase; 0 pads receivers with fewer
        than ``p`` paths.
    azimuth
        ``(n, p)`` azimuths of arrival, radians, world frame.
    count
        ``(n,)`` number of paths at each receiver.
    los
        ``(n,)`` whether the line of sight is among them.
    """

    xy: np.ndarray
    amplitude: np.ndarray
    azimuth: np.ndarray
    count: np.ndarray
    los: np.ndarray

    def power_dbm(self, boresight: np.ndarray, *, pt_dbm: float, gain_dbi: float) -> np.ndarray:
        """Coherent power (dBm) through an antenna, ``boresight`` ``(n,)`` or ``(n, k)``."""
        return coherent_power_dbm(self.amplitude, self.azimuth, boresight, pt_dbm=pt_dbm,
                                  gain_dbi=gain_dbi)


def _sionna() -> Any:
    # Sionna and Mitsuba are the optional [raytrace] extra, loaded only when ray tracing;
    # the variant must be chosen before sionna.rt is imported.
    import mitsuba as mi  # noqa: PLC0415

    mi.set_variant(VARIANT)
    import sionna.rt as rt  # noqa: PLC0415

    return mi, rt


class RayTracer:
    """The ray-traced channel of one map: a loaded scene, emitters placed in turn.

    Parameters
    ----------
    world
        The map (its walls and obstacle height, or the defaults, give the 3D scene).
    freq_hz
        Carrier frequency, Hz.
    options
        Depth, samples, heights, seed.

    Raises
    ------
    InputError
        ``raytrace: propagation: ...`` when the extra or a usable LLVM is missing.

    Attributes
    ----------
    notes
        The scene builder's notes (e.g. a material extrapolated below its ITU range).
    """

    def __init__(self, world: Map, *, freq_hz: float,
                 options: RayTraceOptions = RayTraceOptions()) -> None:
        if not isinstance(options, RayTraceOptions):
            raise InputError("RayTracer", "options", "a RayTraceOptions", describe(options))
        self.freq_hz = finite_number("RayTracer", "freq_hz", freq_hz, low=0.0, strict=True)
        self.options = options
        require_raytrace()
        mi, rt = _sionna()
        self._mi, self._rt = mi, rt
        with tempfile.TemporaryDirectory(prefix="emitter-patrol-scene-") as folder:
            files = write_scene(world, folder, freq_hz=self.freq_hz, by_value=True)
            self.scene = rt.load_scene(str(files.xml), merge_shapes=True)
        self.notes = files.notes
        walls = world.walls or DEFAULT_WALLS
        # Sionna names a material by its <bsdf> id without the "mat-" prefix.
        self._materials = {material_id(m, self.freq_hz, by_value=True).removeprefix("mat-"): m
                           for m in {FLOOR_MATERIAL, walls.material}}
        self.scene.frequency = self.freq_hz
        for name in ("tx_array", "rx_array"):
            setattr(self.scene, name, rt.PlanarArray(num_rows=1, num_cols=1, pattern="iso",
                                                     polarization="V"))
        self._tx = rt.Transmitter("emitter", position=mi.Point3f(0.0, 0.0, 1.0))
        self.scene.add(self._tx)
        self._rx: list[Any] = []
        self._solver = rt.PathSolver(deterministic=True)

    def _receivers(self, n: int) -> list[Any]:
        """Exactly ``n`` receivers in the scene (every receiver is solved), kept between
        blocks and only moved."""
        if len(self._rx) > n:
            self.scene.remove([rx.name for rx in self._rx[n:]])
            del self._rx[n:]
        while len(self._rx) < n:
            rx = self._rt.Receiver(f"rx-{len(self._rx)}",
                                   position=self._mi.Point3f(0.0, 0.0, 0.3))
            self.scene.add(rx)
            self._rx.append(rx)
        return self._rx

    def _solve_block(self, xy: np.ndarray) -> tuple[np.ndarray, ...]:
        o, mi = self.options, self._mi
        for rx, (x, y) in zip(self._receivers(len(xy)), xy):
            rx.position = mi.Point3f(float(x), float(y), o.antenna_height_m)
        paths = self._solver(self.scene, max_depth=o.max_depth, samples_per_src=o.samples_per_src,
                             max_num_paths_per_src=10**6, synthetic_array=True, los=True,
                             specular_reflection=o.reflection, diffuse_reflection=False,
                             refraction=o.refraction, seed=o.seed)
        n = len(xy)
        a_re, a_im = paths.a
        a = (np.array(a_re) + 1j * np.array(a_im))[:n, 0, 0, 0, :]
        tau = np.array(paths.tau)[:n, 0, :]
        phi = np.array(paths.phi_r)[:n, 0, :]
        valid = np.array(paths.valid)[:n, 0, :].astype(bool)
        depth = np.array(paths.interactions)
        # A path with no interaction at all is the line of sight.
        los = valid & (depth[:, :n, 0, :] == 0).all(axis=0) if depth.size else valid
        return phased(a, tau, self.freq_hz, valid), np.where(valid, phi, 0.0), valid, los

    def tune(self, freq_hz: float) -> tuple[str, ...]:
        """Set the carrier frequency, and the materials' permittivity and conductivity at it
        (the ITU-R P.2040 formula, extrapolated outside its range); the notes of the
        materials outside their range."""
        f = finite_number("RayTracer", "freq_hz", freq_hz, low=0.0, strict=True)
        notes = []
        for name, material in sorted(self._materials.items()):
            eps, sigma, inside = material_properties(material, f)
            mat = self.scene.radio_materials[name]
            mat.relative_permittivity = eps
            mat.conductivity = sigma
            if not inside:
                notes.append(f"{material} is outside its ITU range at "
                             f"{f / 1e9:g} GHz: its formula is extrapolated")
        self.scene.frequency = f
        self.freq_hz = f
        return tuple(notes)

    def arrivals(self, emitter_xy: tuple[float, float], rx_xy: np.ndarray) -> Arrivals:
        """The paths from an emitter at ``emitter_xy`` to each position of ``rx_xy`` (n, 2),
        at the tracer's current frequency (:meth:`tune`)."""
        xy = np.asarray(rx_xy, dtype=float).reshape(-1, 2)
        ex, ey = (float(v) for v in emitter_xy)
        self._tx.position = self._mi.Point3f(ex, ey, self.options.emitter_height_m)
        blocks = [self._solve_block(xy[i:i + self.options.block])
                  for i in range(0, len(xy), self.options.block)]
        width = max([b[0].shape[1] for b in blocks] + [1])

        def stack(k: int, fill: Any) -> np.ndarray:
            return np.concatenate([np.pad(b[k], ((0, 0), (0, width - b[k].shape[1])),
                                          constant_values=fill) for b in blocks])

        amp, phi, valid = stack(0, 0.0), stack(1, 0.0), stack(2, False)
        los = stack(3, False).any(axis=1)
        return Arrivals(xy=xy, amplitude=amp, azimuth=phi, count=valid.sum(axis=1), los=los)

    def received_power_dbm(self, rx_xy: np.ndarray, emitter: Any, *, boresight: np.ndarray,
                           gain_dbi: float) -> np.ndarray:
        """Power (dBm) at each row: position ``rx_xy`` (m, 2), antenna along ``boresight`` (m,).

        The rows' distinct positions are solved once (a lap repeats its positions, a turn
        in place holds one); ``emitter`` gives ``x``, ``y``, ``pt_dbm`` and ``freq_hz``
        (the tracer is tuned to it).
        """
        if float(emitter.freq_hz) != self.freq_hz:
            self.tune(float(emitter.freq_hz))
        xy = np.asarray(rx_xy, dtype=float).reshape(-1, 2)
        unique, inverse = np.unique(xy, axis=0, return_inverse=True)
        arr = self.arrivals((emitter.x, emitter.y), unique)
        return coherent_power_dbm(arr.amplitude[inverse.reshape(-1)],
                                  arr.azimuth[inverse.reshape(-1)],
                                  np.asarray(boresight, dtype=float).reshape(-1),
                                  pt_dbm=float(emitter.pt_dbm), gain_dbi=gain_dbi)
