"""Planning: the take-off plan a choice gives for a height (W-JBD, BOTP, a library).

A :class:`PlanChoice` is what a caller asks for: a method (``wjbd``, ``velocity``, ``botp``)
and, for BOTP, where its plan is stored (a plan file, a study's best trial, a library).
:meth:`PlanChoice.plan` turns it into the :class:`~wheeljump.controller.JumpPlan` for one
height; :func:`resolve` checks the height against the robot's reachable range
(:func:`wheeljump.reach.check_height`) first. A wrong combination of the arguments raises
:class:`PlanChoiceError`, whose message names the arguments (and can name them as a
caller's options instead).

This module sits above the plans it chooses from (:mod:`plans`, :mod:`library`,
:mod:`botp`): none of them imports it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from wheeljump import botp, library, plans, reach, wjbd
from wheeljump.controller import JumpPlan
from wheeljump.errors import InputError, SpelledError
from wheeljump.robot import RobotSpec


class PlanChoiceError(SpelledError):
    """A wrong combination of :func:`resolve`'s arguments.

    The message names the arguments (``plan_file``, ``method=botp``); a caller with
    other names for them (a command line's options) spells it its own way with
    :meth:`spelled`.
    """


def pick_method(
    method: str | None = None,
    plan_file: str | Path | None = None,
    study: str | None = None,
    library: str | Path | None = None,
) -> str:
    """The method a choice stands for: ``method``, else botp for a stored plan, else wjbd."""
    if method is not None:
        return method
    return "botp" if plan_file is not None or study is not None or library is not None else "wjbd"


@dataclass(frozen=True)
class PlanChoice:
    """Which plan to jump: a method and, for BOTP, where its plan is stored.

    Attributes:
        method: ``wjbd``, ``velocity`` or ``botp``; None picks botp when a plan file, a
            study or a library is given, else wjbd (see :func:`pick_method`).
        model: the W-JBD model (``refined`` or ``paper``) that plans the baselines.
        stiffness: the virtual spring K_s (N/m) of the wjbd method (None: the robot's,
            :func:`plans.spring`).
        plan_file: a plan JSON (from ``wheeljump optimize --out``) for botp.
        study: a stored study whose best trial is the botp plan.
        storage: the storage URL of ``study`` (default: ``botp.DEFAULT_STORAGE``).
        library: a jump parameter library: a botp plan for any height in its range.
    """

    method: str | None = None
    model: str = "refined"
    stiffness: float | None = None
    plan_file: str | Path | None = None
    study: str | None = None
    storage: str | None = None
    library: str | Path | None = None

    @property
    def picked(self) -> str:
        """The method this choice stands for (:func:`pick_method`)."""
        return pick_method(self.method, self.plan_file, self.study, self.library)

    def plan(self, spec: RobotSpec, height: float) -> JumpPlan:
        """The jump plan for clearance ``height`` (m), a height the caller has checked
        (:func:`wheeljump.reach.check_height`; :func:`resolve` does both).

        Raises:
            PlanChoiceError: a wrong combination of the choice's fields.
            InputError: a bad model, method, file or study, or a stored plan for another
                height.
        """
        wjbd.check_model(self.model)
        method = self.picked
        if method not in plans.METHODS:
            raise InputError(f"unknown method {method!r}; valid methods: {', '.join(plans.METHODS)}")
        if self.library is not None:
            if method != "botp":
                raise PlanChoiceError(
                    lambda a: f"{a('library', None)} gives a BOTP plan, not {a('method', method)}; drop one"
                )
            if self.plan_file is not None or self.study is not None:
                raise PlanChoiceError(
                    lambda a: (
                        f"give one of {a('library', None)}, "
                        f"{a('plan_file', None)}, {a('study', None)}, "
                        f"not several"
                    )
                )
            return plans.botp_plan(spec, library.load(self.library, spec).params_at(spec, height))
        if method != "botp" and (self.plan_file is not None or self.study is not None):
            raise PlanChoiceError(
                lambda a: (
                    f"{a('plan_file', None)} and {a('study', None)} take an optimized plan for "
                    f"{a('method', 'botp')}, not {a('method', method)}; add "
                    f"{a('method', 'botp')} or drop them"
                )
            )
        if method == "wjbd":
            return plans.wjbd_plan(spec, height, self.model, self.stiffness)
        if method == "velocity":
            return plans.velocity_plan(spec, height, self.model)
        if self.plan_file is None and self.study is None:
            raise PlanChoiceError(
                lambda a: (
                    f"{a('method', 'botp')} needs {a('plan_file', 'PLAN.json')}"
                    f" or {a('study', 'NAME')} (from `wheeljump optimize`)"
                )
            )
        if self.plan_file is not None:
            planned, params = plans.load_plan(self.plan_file, spec)
            source = f"plan {self.plan_file}"
        else:
            storage = self.storage or botp.DEFAULT_STORAGE
            planned, params = botp.load_study_plan(spec, storage, str(self.study))
            source = f"study {self.study!r}"
        if abs(planned - height) > 1e-9:
            raise PlanChoiceError(
                lambda a: (
                    f"{source} is for height {planned:g} m, not {height:g} m; "
                    f"pass {a('height', f'{planned:g}')} or optimize for "
                    f"{height:g} m"
                )
            )
        return plans.botp_plan(spec, params)


def resolve(
    spec: RobotSpec,
    height: float,
    method: str | None = None,
    *,
    model: str = "refined",
    stiffness: float | None = None,
    plan_file: str | Path | None = None,
    study: str | None = None,
    storage: str | None = None,
    library: str | Path | None = None,
) -> JumpPlan:
    """The jump plan for clearance ``height`` (m) a choice of method or stored plan gives.

    Args:
        spec: the robot.
        height: desired wheel clearance (m), within the robot's reachable range
            (:func:`wheeljump.reach.check_height`); a stored plan must be for this height.
        method, model, stiffness, plan_file, study, storage, library: the
            :class:`PlanChoice`.

    Raises:
        PlanChoiceError: a wrong combination of the arguments.
        InputError: a bad height, model, file or study.
    """
    reach.check_height(spec, height)
    choice = PlanChoice(method, model, stiffness, plan_file, study, storage, library)
    return choice.plan(spec, height)
