"""Semi-active control laws of the MR dampers: the law a user picks, checked and packed.

The command of each damper is computed in the compiled kernel
(:func:`cargoride.solver.kernel.law_command`) from the sensors a law may use, with the sign
conventions of the literature: for one damper between the pallet (sprung side, vertical
velocity ``v_s`` and acceleration ``a_s`` at the mount) and the chassis (unsprung side, ``v_u``),
``v_rel = v_s - v_u`` (extension positive); the command ``I`` lies in ``[0, I_max]``.

=================== ======================================================================
law                 command
=================== ======================================================================
constant            the given current (no controller)
skyhook             ``I_max`` if ``v_s v_rel >= 0`` else 0 (Karnopp, Crosby, Harwood 1974)
skyhook_continuous  if ``v_s v_rel >= 0``: ``clip(c_sky |v_s| / F_ref I_max, 0, I_max)``, else 0
groundhook          ``I_max`` if ``-v_u v_rel >= 0`` else 0 (Valasek et al. 1997)
hybrid              ``sigma = alpha v_s - (1 - alpha) v_u``; ``I_max`` if ``sigma v_rel >= 0``
                    else 0 (Goncalves, Ahmadian 2003)
add                 ``I_max`` if ``a_s v_rel > 0`` else 0 (Savaresi et al. 2005)
sh_add              the skyhook rule if ``a_s^2 - w_c^2 v_s^2 <= 0``, else the ADD rule
                    (Savaresi, Spelta 2007; ``w_c`` the crossover frequency)
=================== ======================================================================

Every law but ``constant`` is sampled and held at ``rate``: the integrator stops at each
controller sample, evaluates the law on the state there and holds the command until the next
sample, so the right-hand side stays smooth inside every step (docs/control.md).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from cargoride.errors import InputError, UnknownNameError, check_finite, check_positive

LAWS = (
    "constant",
    "skyhook",
    "skyhook_continuous",
    "groundhook",
    "hybrid",
    "add",
    "sh_add",
)
"""The control laws, in the order of their compiled id (``kernel.LAW_*``)."""

N_LAW_PARAMETERS = 6
"""Packed per damper: law id, I_max [A], c_sky [N s/m], F_ref [N], alpha [-], w_c [rad/s]."""


@dataclass(frozen=True)
class ControlLaw:
    """A semi-active control law, the same for the four dampers.

    Parameters
    ----------
    law : the control law, one of :data:`LAWS`: ``constant``, ``skyhook``,
        ``skyhook_continuous``, ``groundhook``, ``hybrid``, ``add``, ``sh_add``. [-]
    i_max : the largest command; ``None`` takes each damper's ``max_input``. [A or V]
    c_sky : skyhook damping of ``skyhook_continuous``. [N s/m]
    f_ref : force that ``c_sky |v_s|`` is compared with (``skyhook_continuous``). [N]
    alpha : weight of the skyhook part of ``hybrid``, 0 (groundhook) .. 1 (skyhook). [-]
    crossover : crossover frequency ``w_c`` of ``sh_add``. [rad/s]
    rate : controller sample rate (sample-and-hold). [Hz]
    """

    law: str = "constant"
    i_max: float | None = None
    c_sky: float = 2200.0
    f_ref: float = 2000.0
    alpha: float = 0.5
    crossover: float = 2.0 * np.pi * 3.0
    rate: float = 1000.0

    def __post_init__(self) -> None:
        if self.law not in LAWS:
            raise UnknownNameError("control.law", str(self.law), LAWS)
        if self.i_max is not None:
            check_positive("control.i_max", self.i_max)
        check_finite("control.c_sky", self.c_sky)
        if self.c_sky < 0:
            raise InputError("control.c_sky", self.c_sky, "a damping >= 0 N s/m")
        check_positive("control.f_ref", self.f_ref)
        check_finite("control.alpha", self.alpha)
        if not 0.0 <= self.alpha <= 1.0:
            raise InputError("control.alpha", self.alpha, "a weight in 0 .. 1")
        check_positive("control.crossover", self.crossover)
        check_positive("control.rate", self.rate)

    @property
    def switching(self) -> bool:
        """Whether the law depends on the state (sampled and held at ``rate``)."""
        return self.law != "constant"

    def pack(self, max_inputs: np.ndarray) -> np.ndarray:
        """The law's parameters for each damper, ``(4, N_LAW_PARAMETERS)``.

        ``max_inputs`` is each damper's ``max_input``; a given ``i_max`` above it is refused.
        """
        rows = np.empty((len(max_inputs), N_LAW_PARAMETERS))
        for k, limit in enumerate(max_inputs):
            i_max = float(limit) if self.i_max is None else float(self.i_max)
            if i_max > limit:
                raise InputError("control.i_max", i_max, f"at most the damper's max_input {limit}")
            law = float(LAWS.index(self.law))
            rows[k] = (law, i_max, self.c_sky, self.f_ref, self.alpha, self.crossover)
        return rows

    def sample_times(self, duration: float) -> np.ndarray:
        """The controller's sample times inside ``(0, duration)`` (none for ``constant``). [s]"""
        if not self.switching:
            return np.zeros(0)
        n = int(np.floor(duration * self.rate - 1e-9))
        return np.arange(1, n + 1) / self.rate

    def attrs(self) -> dict[str, object]:
        """The law's settings, for the provenance attributes of a result."""
        return asdict(self)

    def describe(self) -> str:
        """One line naming the law and the settings it uses."""
        used = {
            "constant": (),
            "skyhook": ("i_max", "rate"),
            "skyhook_continuous": ("i_max", "c_sky", "f_ref", "rate"),
            "groundhook": ("i_max", "rate"),
            "hybrid": ("i_max", "alpha", "rate"),
            "add": ("i_max", "rate"),
            "sh_add": ("i_max", "crossover", "rate"),
        }[self.law]
        shown = {
            **self.attrs(),
            "i_max": "the damper's max_input" if self.i_max is None else self.i_max,
        }
        units = {"i_max": " A", "c_sky": " N s/m", "f_ref": " N", "crossover": " rad/s",
                 "rate": " Hz"}  # fmt: skip
        if self.i_max is None:
            units["i_max"] = ""
        values = ", ".join(
            f"{name} = {shown[name]:g}{units.get(name, '')}"
            if isinstance(shown[name], float)
            else f"{name} = {shown[name]}"
            for name in used
        )
        return f"{self.law} ({values})" if values else self.law


__all__ = ["LAWS", "N_LAW_PARAMETERS", "ControlLaw"]
