"""The graders give each answer the points it earns: the solution full marks even when it warns,
logs and prints; the released version zero; and each plausible wrong answer exactly the points of
the checks it still passes, check by check, whatever it gets wrong elsewhere."""

from __future__ import annotations

import html

import nbformat
import pytest

from wholebody import homework as hw
from wholebody.homework.answers import answered

# assignment -> [(the mistake, {answer cell: (text, replacement)}, {question: points it must get})]
WRONG_ANSWERS = {
    "01_centroidal_momentum": [
        ("a sign flip in the angular rows", {"momentum_matrix": ("skew(c_i - c)", "skew(c - c_i)")},
         {"q1_com": 2, "q2_momentum_matrix": 1.5, "q3_body_momenta": 0}),
        ("Q1 raises an error (Q2 and Q3 are graded with the package's COM)",
         {"system_com": ("total, weighted = 0.0, np.zeros(3)", "raise ValueError('not yet')")},
         {"q1_com": 0, "q2_momentum_matrix": 4, "q3_body_momenta": 2}),
        ("the COM divided by the number of bodies", {"system_com": ("weighted / total", "weighted / 13")},
         {"q1_com": 0.5, "q2_momentum_matrix": 4, "q3_body_momenta": 2}),
        ("A sized for LittleDog only", {"momentum_matrix": ("np.zeros((6, robot.nv))", "np.zeros((6, 18))")},
         {"q1_com": 2, "q2_momentum_matrix": 3.25, "q3_body_momenta": 1.5}),
        ("the inertia left in body axes", {"momentum_matrix": ("R @ inertia @ R.T @ J_w", "inertia @ J_w")},
         {"q1_com": 2, "q2_momentum_matrix": 1.5, "q3_body_momenta": 0}),
    ],
    "02_gaze_constraint": [
        ("a sign flip in the Jacobian",
         {"gaze_class": ("u @ (-skew(a) @ jac[:3])", "u @ (skew(a) @ jac[:3])")},
         {"q1_value": 2, "q2_jacobian": 0, "q3_ik": 0}),          # its IK fails with the wrong Jacobian
        ("inverse kinematics without the feet", {"reach_and_look": ('for foot in ("l_foot", "r_foot"):',
                                                                    "for foot in ():")},
         {"q1_value": 2, "q2_jacobian": 3, "q3_ik": 1.5}),
        ("the axis not rotated into the world",
         {"gaze_class": ("a = pose[:3, :3] @ self.axis", "a = self.axis")},
         {"q1_value": 0.5, "q2_jacobian": 0, "q3_ik": 0}),
        ("the direction not normalized", {"gaze_class": ("u = d / dist", "u = d")},
         {"q1_value": 0.5, "q2_jacobian": 0, "q3_ik": 0}),
    ],
    "03_scp_iteration": [
        ("a trust radius never shrunk", {"judge_step": ("return False, radius * (0.7 if ratio < 0 else 0.9)",
                                                        "return False, radius")},
         {"q1_linearize": 2, "q2_subproblem": 4, "q3_judge": 1.1}),
        ("linearize raises an error (Q2 and Q3 are graded with the package's)",
         {"linearize": ("c, rows, cols, vals, ineq = problem.nonlinear(x)", "raise RuntimeError('not yet')")},
         {"q1_linearize": 1, "q2_subproblem": 4, "q3_judge": 2}),
        ("inequality rows counted as equalities", {"linearize": ("np.maximum(0.0, -c[ineq]).sum()",
                                                                    "np.abs(c[ineq]).sum()")},
         {"q1_linearize": 1, "q2_subproblem": 4, "q3_judge": 2}),
        ("no trust region", {"subproblem": (", cp.abs(x - x_bar) <= radius]", "]")},
         {"q1_linearize": 2, "q2_subproblem": 0, "q3_judge": 2}),
        ("a step accepted whenever the merit falls", {"judge_step": ("and ratio > 0.1", "and ratio > 0")},
         {"q1_linearize": 2, "q2_subproblem": 4, "q3_judge": 1.5}),
    ],
    "04_new_gait": [
        ("the back left foot lifting a knot early",
         {"pace_table": ('"back_left_foot": (4, 17)', '"back_left_foot": (4, 16)')},
         {"q1_table": 1.5, "q2_solve": 4, "q3_flight": 2}),
        ("the mirror image: the right legs in stance",
         {"pace_table": ('{"front_left_foot": (4, 17), "back_left_foot": (4, 17),\n'
                         '               "front_right_foot": None, "back_right_foot": None}',
                         '{"front_right_foot": (4, 17), "back_right_foot": (4, 17),\n'
                         '               "front_left_foot": None, "back_left_foot": None}')},
         {"q1_table": 1.75, "q2_solve": 4, "q3_flight": 2}),
        ("flight judged by the feet's centres", {"flight_knots": ("[0][2] - point.radius", "[0][2]")},
         {"q1_table": 2, "q2_solve": 4, "q3_flight": 1.5}),
        ("a solve stopped early", {"solve_pace": ("result = solve(problem, x0)",
                                                  "result = solve(problem, x0, max_iterations=3)")},
         {"q1_table": 2, "q2_solve": 1.5, "q3_flight": 1.5}),
    ],
    "05_contact_without_schedule": [
        ("a missing h in the position rows (Q2 and Q3 are graded with the reference rows)",
         {"dynamics": ("z[1:] - z[:-1] - h * v[1:]", "z[1:] - z[:-1] - v[1:]")},
         {"q1_dynamics": 1, "q2_relaxed": 3, "q3_homotopy": 3}),
        ("no homotopy: the last relaxation straight from the guess",
         {"homotopy": ("for eps in epsilons:", "for eps in epsilons[-1:]:")},
         {"q1_dynamics": 2, "q2_relaxed": 3, "q3_homotopy": 0.25}),     # its contact_knots is right
        ("contact judged at 1 cm", {"homotopy": ("split(x)[0] <= 1e-3", "split(x)[0] <= 1e-2")},
         {"q1_dynamics": 2, "q2_relaxed": 3, "q3_homotopy": 2.75}),     # caught on a trajectory made for it
        ("not at rest at the end", {"solve_landing": ("+ [(0.0, 0.0)]", "+ [(None, None)]")},
         {"q1_dynamics": 2, "q2_relaxed": 2.5, "q3_homotopy": 3}),
    ],
}


@pytest.fixture(scope="module")
def released(tmp_path_factory):
    out = tmp_path_factory.mktemp("release")
    return {p.parent.name: p for p in hw.release(out)}


def test_every_assignment_has_at_least_four_wrong_answers():
    assert sorted(WRONG_ANSWERS) == sorted(hw.assignments())
    for name, wrong in WRONG_ANSWERS.items():
        assert len(wrong) >= 4, name
        for _, _, points in wrong:
            assert set(points) == set(hw.assignment(name).points), name


@pytest.mark.parametrize("name", sorted(WRONG_ANSWERS))
def test_each_answer_gets_the_points_of_the_checks_it_passes(name, released, tmp_path):
    item = hw.assignment(name)
    folder = tmp_path / "submissions"
    folder.mkdir()
    nbformat.write(answered(released[name], item, noisy=True), folder / "solution.ipynb")
    (folder / "blank.ipynb").write_text(released[name].read_text())
    for k, (_, mistakes, _) in enumerate(WRONG_ANSWERS[name]):
        nbformat.write(answered(released[name], item, mistakes), folder / f"wrong{k}.ipynb")
    # the points are what this test is about: a generous time limit, so that a loaded test machine
    # does not turn a slow solve into a timeout (the limits have their own test in test_homework.py)
    table = hw.grade(folder, name, out=tmp_path / "grades.csv", time_limit=900)

    solution, blank = table.row("solution"), table.row("blank")
    assert solution.points == item.points and not solution.error, \
        f"the solution, with a warning, a log line and prints in every answer, scores {solution.points}: " \
        f"{solution.feedback}"
    assert not solution.feedback
    assert blank.points == {q: 0.0 for q in item.questions} and not blank.error
    assert any("not answered yet" in f for f in blank.feedback), blank.feedback
    for k, (what, _, expected) in enumerate(WRONG_ANSWERS[name]):
        row = table.row(f"wrong{k}")
        assert row.points == pytest.approx({q: float(p) for q, p in expected.items()}), \
            f"{what}: scores {row.points}: {row.feedback}"
        assert row.total < item.max_total and not row.error
        # every lost point is explained by a failed check with a message
        lost = [f for f in row.feedback if f.split(":")[0].split("/")[0] in item.questions]
        assert lost, f"{what}: no check says what is wrong"
        for q in item.questions:
            assert row.points[q] == pytest.approx(sum(r.scored for r in row.checks[q])), (what, q)
    # a feedback page per student, and the per-check columns sum to the questions' points
    for row in table.rows:
        assert row.page.is_file() and row.notebook.is_file(), row.student
        page = row.page.read_text()
        for _, spec in table.check_columns():
            assert html.escape(spec.what) in page, (row.student, spec.id)
