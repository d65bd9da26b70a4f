"""Building blocks for the parametric models: links with primitive geometry and solid-body inertia."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from vkc_up.kinematics import se3
from vkc_up.kinematics.tree import Joint, placeholder_inertial

RGBA = tuple[float, float, float, float]


def _origin(xyz: Sequence[float], rpy: Sequence[float]) -> np.ndarray:
    return se3.xyz_rpy_to_matrix(xyz, rpy)


def _material(rgba: RGBA | None):
    import yourdfpy

    if rgba is None:
        return None
    # PyBullet rejects a <material> without a name
    name = "rgba_" + "_".join(f"{float(c):g}" for c in rgba)
    return yourdfpy.Material(name=name, color=yourdfpy.Color(rgba=np.asarray(rgba, dtype=float)))


def box_inertia(mass: float, size: Sequence[float]) -> np.ndarray:
    """Inertia tensor of a solid box about its centre."""
    x, y, z = size
    return np.diag([mass * (y * y + z * z) / 12.0, mass * (x * x + z * z) / 12.0, mass * (x * x + y * y) / 12.0])


def cylinder_inertia(mass: float, radius: float, length: float) -> np.ndarray:
    """Inertia tensor of a solid cylinder (axis z) about its centre."""
    i = mass * (3 * radius * radius + length * length) / 12.0
    return np.diag([i, i, mass * radius * radius / 2.0])


class LinkBuilder:
    """Accumulates the shapes of one link, then builds a ``yourdfpy.Link``.

    Args:
        name: link name.
        rgba: default colour of the visuals.
    """

    def __init__(self, name: str, rgba: RGBA | None = (0.7, 0.7, 0.7, 1.0)):
        self.name = name
        self.rgba = rgba
        self.visuals = []
        self.collisions = []
        self.inertial = None

    def _add(self, geometry, xyz, rpy, collision: bool, visual: bool, rgba: RGBA | None):
        import yourdfpy

        T = _origin(xyz, rpy)
        if visual:
            self.visuals.append(
                yourdfpy.Visual(name=None, origin=T, geometry=geometry, material=_material(rgba or self.rgba))
            )
        if collision:
            self.collisions.append(yourdfpy.Collision(name=None, origin=T.copy(), geometry=geometry))
        return self

    def box(self, size, xyz=(0, 0, 0), rpy=(0, 0, 0), *, collision=True, visual=True, rgba=None) -> "LinkBuilder":
        """Add a box of ``size`` (x, y, z) centred at ``xyz``."""
        import yourdfpy

        g = yourdfpy.Geometry(box=yourdfpy.Box(size=np.asarray(size, dtype=float)))
        return self._add(g, xyz, rpy, collision, visual, rgba)

    def cylinder(self, radius, length, xyz=(0, 0, 0), rpy=(0, 0, 0), *, collision=True, visual=True, rgba=None):
        """Add a cylinder (axis z of its origin) centred at ``xyz``."""
        import yourdfpy

        g = yourdfpy.Geometry(cylinder=yourdfpy.Cylinder(radius=float(radius), length=float(length)))
        return self._add(g, xyz, rpy, collision, visual, rgba)

    def sphere(self, radius, xyz=(0, 0, 0), *, collision=True, visual=True, rgba=None) -> "LinkBuilder":
        """Add a sphere centred at ``xyz``."""
        import yourdfpy

        g = yourdfpy.Geometry(sphere=yourdfpy.Sphere(radius=float(radius)))
        return self._add(g, xyz, (0, 0, 0), collision, visual, rgba)

    def mass(self, mass: float, xyz=(0, 0, 0), inertia: np.ndarray | None = None) -> "LinkBuilder":
        """Set the inertial: ``mass`` at ``xyz``; inertia defaults to a 0.1 m solid cube's."""
        import yourdfpy

        I = box_inertia(mass, (0.1, 0.1, 0.1)) if inertia is None else np.asarray(inertia, dtype=float)
        self.inertial = yourdfpy.Inertial(origin=_origin(xyz, (0, 0, 0)), mass=float(mass), inertia=I)
        return self

    def build(self):
        """The ``yourdfpy.Link``; a link without mass gets a 1 g placeholder (PyBullet would assume 1 kg)."""
        import yourdfpy

        if self.inertial is None:
            self.inertial = placeholder_inertial()
        return yourdfpy.Link(name=self.name, inertial=self.inertial, visuals=self.visuals, collisions=self.collisions)


def fixed(name: str, parent: str, child: str, xyz=(0, 0, 0), rpy=(0, 0, 0)) -> Joint:
    """A fixed joint."""
    return Joint(name=name, type="fixed", parent=parent, child=child, origin=_origin(xyz, rpy))


def revolute(
    name, parent, child, xyz=(0, 0, 0), rpy=(0, 0, 0), axis=(0, 0, 1), lower=-np.pi, upper=np.pi, velocity=1.0, effort=10.0,
    damping=None,
) -> Joint:
    """A revolute joint."""
    return Joint(
        name=name, type="revolute", parent=parent, child=child, origin=_origin(xyz, rpy), axis=np.asarray(axis, float),
        lower=float(lower), upper=float(upper), velocity=float(velocity), effort=float(effort), damping=damping,
    )


def prismatic(
    name, parent, child, xyz=(0, 0, 0), rpy=(0, 0, 0), axis=(1, 0, 0), lower=0.0, upper=1.0, velocity=1.0, effort=10.0,
    damping=None,
) -> Joint:
    """A prismatic joint."""
    return Joint(
        name=name, type="prismatic", parent=parent, child=child, origin=_origin(xyz, rpy), axis=np.asarray(axis, float),
        lower=float(lower), upper=float(upper), velocity=float(velocity), effort=float(effort), damping=damping,
    )
