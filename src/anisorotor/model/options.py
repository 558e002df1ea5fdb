"""The ``[model]`` options of a rotor, typed: which shaft model, and what the pipeline is asked to do."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["ModelOptions"]


@dataclass(frozen=True)
class ModelOptions:
    """How the shaft is modelled (``[model]`` of a case file; docs/case-files.md).

    Attributes
    ----------
    shaft : {"massless", "distributed"}
        The seed's massless shaft, or distributed mass (finite elements).
    shear : bool
        Timoshenko shear deformation (either shaft model).
    rotary_inertia : bool
        Rotary inertia of the shaft's slices (distributed shaft).
    mass_matrix : {"consistent", "lumped"}
        Distributed mass: consistent or lumped at the nodes.
    divisions : tuple of int
        Sub-elements per case element (default 1 each).
    modes : int or None
        A request to the equations pipeline: modal reduction to this many modes.
    taper : {"shapes", "flexibility"}
        Stiffness of tapered elements: from the (Timoshenko) shape functions, as ROSS forms it
        (default), or the exact static stiffness by the flexibility route.

    Examples
    --------
    >>> ModelOptions.from_dict({"shaft": "distributed", "modes": 8}).distributed
    True
    """

    shaft: str = "massless"
    shear: bool = False
    rotary_inertia: bool = True
    mass_matrix: str = "consistent"
    divisions: tuple = ()
    modes: int | None = None
    taper: str = "shapes"

    @property
    def distributed(self) -> bool:
        return self.shaft == "distributed"

    @classmethod
    def from_dict(cls, d: dict | None) -> "ModelOptions":
        d = dict(d or {})
        unknown = set(d) - set(cls.__dataclass_fields__)
        if unknown:
            raise ValueError(f"model.{sorted(unknown)[0]}: unknown model option")
        if "divisions" in d:
            d["divisions"] = tuple(int(v) for v in (d["divisions"] or ()))
        if d.get("shaft", "massless") not in ("massless", "distributed"):
            raise ValueError(f"model.shaft: must be 'massless' or 'distributed', got {d['shaft']!r}")
        if d.get("mass_matrix", "consistent") not in ("consistent", "lumped"):
            raise ValueError(f"model.mass_matrix: must be 'consistent' or 'lumped', got {d['mass_matrix']!r}")
        if d.get("taper", "shapes") not in ("shapes", "flexibility"):
            raise ValueError(f"model.taper: must be 'shapes' or 'flexibility', got {d['taper']!r}")
        return cls(**d)
