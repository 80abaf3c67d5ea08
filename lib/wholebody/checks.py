"""The plan certificate's shape: rows of checks, each a value with its units and the threshold
it must stay within, in two parts. The first says that the plan solves its problem (the
planner's integration, coupling and contact rows, at the knots, in the planner's tolerance);
the second, that the motion is physical between the knots as at them (contact over whole
intervals, no slip where a force acts, the floating-base residual, bodies apart, the model's
limits). :func:`wholebody.verify.verify_trajectory` fills it."""

from __future__ import annotations

from dataclasses import dataclass, field

from .errors import UnknownNameError


@dataclass(frozen=True)
class CheckRow:
    """One check of a plan: its largest value over the knots, its units, the threshold it must
    stay within (None: reported only) and a note."""

    name: str
    value: float
    units: str
    threshold: float | None = None
    note: str = ""

    @property
    def passed(self) -> bool | None:
        return None if self.threshold is None else bool(self.value <= self.threshold)


def _lines(rows: list[CheckRow], width: int) -> list[str]:
    out = []
    for r in rows:
        mark = {True: "pass", False: "FAIL", None: "-"}[r.passed]
        limit = "-" if r.threshold is None else f"{r.threshold:9.1e}"
        out.append(f"{r.name:{width}s}  {r.value:10.2e}  {limit:>9s}  {mark:4s}  {r.units}"
                   + (f"  ({r.note})" if r.note else ""))
    return out


@dataclass
class TrajectoryReport:
    """The plan certificate: ``rows``, the checks that the plan solves its problem, and
    ``physics``, the checks that its motion is physical between the knots (each row its
    largest value, with its threshold and a pass or fail mark), and the largest torque of every
    joint with its effort limit. :attr:`passed` is the verdict of the first part,
    :attr:`physical` of the second."""

    rows: list[CheckRow]
    joint_torques: dict[str, tuple[float, float]] = field(default_factory=dict)   # (max |tau|, limit) [N m]
    physics: list[CheckRow] = field(default_factory=list)

    def value(self, name: str) -> float:
        return self.row(name).value

    def row(self, name: str) -> CheckRow:
        for r in self.rows + self.physics:
            if r.name == name:
                return r
        raise UnknownNameError("check", name, [r.name for r in self.rows + self.physics])

    @property
    def passed(self) -> bool:
        """Every check of the first part that has a threshold is within it: the plan solves
        its problem."""
        return all(r.passed is not False for r in self.rows)

    @property
    def physical(self) -> bool:
        """Every check of the second part that has a threshold is within it."""
        return all(r.passed is not False for r in self.physics)

    def failed(self) -> list[str]:
        return [r.name for r in self.rows if r.passed is False]

    def unphysical(self) -> list[str]:
        return [r.name for r in self.physics if r.passed is False]

    def table(self) -> str:
        width = max(len(r.name) for r in self.rows + self.physics)
        lines = [f"{'check':{width}s}  {'max value':>10s}  {'threshold':>9s}  {'ok':4s}  units",
                 "-" * (width + 40)] + _lines(self.rows, width)
        verdict = "PASSED" if self.passed else "FAILED: " + ", ".join(self.failed())
        lines.append(f"{'certificate':{width}s}  {verdict}")
        if self.physics:
            lines += ["", "physics between the knots", "-" * (width + 40)] + _lines(self.physics, width)
            verdict = "PHYSICAL" if self.physical else "NOT PHYSICAL: " + ", ".join(self.unphysical())
            lines.append(f"{'physics':{width}s}  {verdict}")
        return "\n".join(lines)


__all__ = ["CheckRow", "TrajectoryReport"]
