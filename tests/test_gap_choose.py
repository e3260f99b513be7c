"""The gap workflow's choice among accounts that passed (``_choose`` of
``wetclutch.workflows.gap._close``) on made-up scores: who beats whom by the margins, the
ambiguous rounds and their fixed rule, and that moving a score by round-off or the accounts'
order changes nothing."""

from types import SimpleNamespace

import pytest

from wetclutch.cli._output import gap as gap_line
from wetclutch.workflows.gap import _close
from wetclutch.workflows.gap._model import BIC_MIN

ERROR = 0.001   # each held-out gap's standard error


def account(name: str, d_bic: float, gaps: tuple[float, float], k: int = 1,
            term: bool = False) -> dict:
    trial = {"names": [name], "delta_bic": d_bic, "k": k, "model": None,
             "held_out": {"gap": list(gaps), "noise": [ERROR, ERROR]},
             "fit": SimpleNamespace(names=[f"{name}.p"], values=[1.0], stderr=[0.1])}
    if term:
        trial["entry"] = {"channel": name, "driver": "time", "parameters": {"time_1": 1.0}}
    return trial


@pytest.fixture
def choose(monkeypatch):
    """``_choose`` with the separating duty stubbed (it simulates the accounts' models)."""
    monkeypatch.setattr(_close, "separating_duty_of_accounts",
                        lambda a, b, traces: {"duty": "a dwell", "difference": 0.0})

    def run(passing, terms=(), order=("a", "b", "c")):
        report = {"ambiguous": []}
        chosen = _close._choose(list(passing), list(terms), list(order), [], report,
                                lambda _: None)
        return chosen["names"][0], report["ambiguous"]
    return run


def test_a_larger_gain_by_the_margin_wins_when_no_fold_disagrees(choose):
    assert choose([account("a", 100.0, (0.020, 0.020)),
                   account("b", 100.0 + BIC_MIN, (0.0205, 0.0195))]) == ("b", [])


def test_gains_within_the_margin_and_gaps_within_their_errors_are_ambiguous(choose):
    a, b = account("a", 100.0, (0.020, 0.020), k=2), account("b", 105.0, (0.0205, 0.0195))
    name, ambiguous = choose([a, b])
    assert name == "b"   # fewer parameters, though its gain is the larger too
    assert [x["label"] for x in ambiguous[0]["accounts"]] == ["b", "a"]
    assert ambiguous[0]["chosen"] == ["b"] and ambiguous[0]["separating_duty"]["duty"]
    assert ambiguous[0]["accounts"][1]["parameters"] == {"a.p": 1.0}
    # the same parameters: the candidates' order decides, not the gains
    a["k"] = 1
    assert choose([b, a])[0] == "a"


def test_round_off_on_a_score_or_the_accounts_order_changes_nothing(choose):
    """Gains 1e-9 apart either way (the old rule took the larger: a coin flip), one account
    holding out better beyond the errors on both folds: it wins every time."""
    for delta in (-1e-9, 0.0, 1e-9):
        a = account("a", 100.0 + delta, (0.020, 0.020))
        b = account("b", 100.0, (0.017, 0.017))
        assert choose([a, b]) == choose([b, a]) == ("b", [])


def test_a_gain_and_a_hold_out_that_disagree_are_ambiguous(choose):
    # a gains 20 more, but b holds out better beyond the error on one fold
    name, ambiguous = choose([account("a", 120.0, (0.020, 0.020)),
                              account("b", 100.0, (0.017, 0.020))])
    assert name == "a" and len(ambiguous) == 1


def test_a_term_needs_both_the_larger_gain_and_the_lower_hold_out(choose):
    library = account("a", 100.0, (0.020, 0.020))
    # a larger gain alone: neither beats the other, the library effect is taken
    name, ambiguous = choose([library], [account("sensor", 130.0, (0.0199, 0.0201), term=True)])
    assert name == "a" and ambiguous[0]["accounts"][1]["label"] == "sensor term ~ time"
    # both: the term
    assert choose([library], [account("sensor", 130.0, (0.015, 0.015), term=True)]) == (
        "sensor", [])


def test_the_cli_line_names_the_accounts_and_the_one_taken(choose):
    _, ambiguous = choose([account("a", 100.0, (0.020, 0.020)),
                           account("b", 101.0, (0.020, 0.020))])
    report = {"gap_initial": 0.1, "gap_final": 0.02, "noise_floor": 0.01, "added": ["a"],
              "not_identifiable": [], "unexplained": False, "ambiguous": ambiguous}
    assert "ambiguous: a or b (took a); " in gap_line(report, "gap.json")
