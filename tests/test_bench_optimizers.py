"""The Advisor-style optimizer of bench/optimizers.py on a toy 2-D quadratic (fast)."""

import numpy as np
import pytest

pytest.importorskip("sklearn")

from bench.optimizers import advisor_minimize, advisor_suggest, answer, trials_to  # noqa: E402

LOWER, UPPER = np.array([-1.0, -1.0]), np.array([1.0, 1.0])


def quadratic(x: np.ndarray) -> float:
    return float((x[0] - 0.3) ** 2 + (x[1] + 0.2) ** 2)


@pytest.mark.parametrize("kappa", [5.0, -5.0])
def test_advisor_improves_on_its_random_start_and_is_seeded(kappa):
    run = [
        advisor_minimize(
            quadratic, LOWER, UPPER, trials=14, seed=3, kappa=kappa, n_random=6, n_candidates=2000, restarts=2
        )
        for _ in range(2)
    ]
    xs, ys, _ = run[0]
    assert xs.shape == (14, 2) and np.all((xs >= LOWER) & (xs <= UPPER))
    assert ys.min() < ys[:6].min()
    np.testing.assert_array_equal(xs, run[1][0])  # same seed, same points


def test_the_sign_bug_shuns_uncertainty_and_the_lcb_seeks_it():
    rng = np.random.default_rng(0)
    x = rng.uniform(LOWER, UPPER, size=(6, 2))
    y = np.array([quadratic(p) for p in x])

    def distance_to_data(kappa: float) -> float:
        p, _ = advisor_suggest(x, y, LOWER, UPPER, np.random.default_rng(1), kappa, 2000, 2)
        return float(np.min(np.linalg.norm(x - p, axis=1)))

    assert distance_to_data(5.0) < 0.5 * distance_to_data(-5.0)


def test_answer_and_trials_to_follow_botp_rules():
    recs = [
        {"objective": 0.01, "height_error": 0.004, "feasible": True},
        {"objective": 0.001, "height_error": 0.02, "feasible": False},
        {"objective": 0.02, "height_error": 0.0005, "feasible": True},
        {"objective": 0.005, "height_error": 0.003, "feasible": True},
    ]
    assert trials_to(recs, 0.005) == 1 and trials_to(recs, 0.001) == 3
    assert trials_to(recs, 0.0001) is None
    assert answer(recs) is recs[2]  # the only feasible one within 0.1 % beats lower objectives
    assert answer(recs[:2] + recs[3:]) is recs[3]  # none within: least objective, feasible
    assert answer([recs[1]]) is None
