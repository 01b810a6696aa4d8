"""Tests of ddr_escape.game: parameters, validation and ratios."""

from __future__ import annotations

import dataclasses

import pytest
from hypothesis import given
from hypothesis import strategies as st

from ddr_escape import Game


def test_ratios_of_the_paper_game():
    g = Game.paper()
    assert (g.evader_speed, g.pursuer_speed, g.half_axle, g.detection_radius) == (1, 0.6, 1, 2)
    assert g.rho_v == pytest.approx(0.6)
    assert g.rho_l == 2.0
    assert g.turn_rate == 1.0


def test_is_immutable():
    g = Game.paper()
    with pytest.raises(dataclasses.FrozenInstanceError):
        g.evader_speed = 2.0


@given(
    rho_v=st.floats(0, 0.999),
    rho_l=st.floats(1.001, 1000),
    vr=st.floats(0.01, 100),
    b=st.floats(0.01, 100),
)
def test_from_ratios_round_trips(rho_v, rho_l, vr, b):
    g = Game.from_ratios(rho_v, rho_l, evader_speed=vr, half_axle=b)
    assert g.rho_v == pytest.approx(rho_v, rel=1e-12, abs=1e-15)
    assert g.rho_l == pytest.approx(rho_l, rel=1e-12)


@pytest.mark.parametrize(("rho_v", "rho_l"), [(1.0, 2.0), (-0.1, 2.0), (0.5, 1.0), (0.5, 0.5)])
def test_from_ratios_validates(rho_v, rho_l):
    with pytest.raises(ValueError, match="rho_"):
        Game.from_ratios(rho_v, rho_l)


def test_every_method_documents_its_parameters_and_returns_in_place():
    import inspect

    from numpydoc.docscrape import FunctionDoc

    own = {name: fn for name, fn in vars(Game).items()
           if inspect.isfunction(fn) and not name.startswith("_")}
    assert len(own) >= 15
    for name, fn in own.items():
        doc = FunctionDoc(fn)
        params = [p for p in inspect.signature(fn).parameters if p != "self"]
        documented = [n.strip() for p in doc["Parameters"] for n in p.name.split(",")]
        assert documented == params, (name, documented, params)
        assert doc["Returns"], name
        summary = " ".join(doc["Summary"])
        assert summary and not summary.startswith("See "), name
        assert "Computed by" in " ".join(doc["Notes"]), name  # and where it lives
