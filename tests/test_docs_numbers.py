"""The result tables of docs/paper.md and docs/accuracy.md are what the committed files say.

Each <!-- drumlmp:NAME --> block is regenerated from runs/results/ by
drumlmp.analysis.paper_report.doc_blocks and must equal the page's (after a campaign adds runs:
``python -m drumlmp.analysis.paper_report report`` then ``... docs``); the full-scale
price quoted in docs/paper.md is recomputed with drumlmp estimate at each quoted rate. No
simulation here.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest

from drumlmp.analysis import paper_report

pytestmark = pytest.mark.unit

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "runs" / "results"


@pytest.fixture(scope="module")
def blocks() -> dict[str, str]:
    return paper_report.doc_blocks(RESULTS)


@pytest.mark.parametrize("doc", paper_report.DOCS, ids=lambda p: p.name)
def test_every_result_block_is_the_committed_files(doc, blocks):
    text = doc.read_text(encoding="utf-8")
    names = re.findall(r"<!-- drumlmp:([a-z_]+) -->", text)
    assert names, f"{doc.name} holds no result block"
    missing = [n for n in names if n not in blocks]
    assert not missing, f"{doc.name}: blocks nothing generates: {missing}"
    fresh = paper_report.update_docs(text, blocks)
    assert fresh == text, (f"{doc.name} differs from runs/results/: run python -m "
                           "drumlmp.analysis.paper_report docs")


def test_update_docs_replaces_only_the_named_blocks():
    text = ("a\n<!-- drumlmp:x -->\nold\n<!-- /drumlmp:x -->\nb\n"
            "<!-- drumlmp:y -->\n<!-- /drumlmp:y -->\n")
    out = paper_report.update_docs(text, {"x": "| new |", "z": "unused"})
    assert out == ("a\n<!-- drumlmp:x -->\n| new |\n<!-- /drumlmp:x -->\nb\n"
                   "<!-- drumlmp:y -->\n\n<!-- /drumlmp:y -->\n")
    assert paper_report.update_docs(out, {"x": "| new |"}) == out  # a fixed point


def _power(x: float) -> str:
    """2.03e4 as the page writes it, 2.03·10⁴."""
    mantissa, exponent = f"{x:.3g}".split("e+")
    sup = str.maketrans("0123456789", "⁰¹²³⁴⁵⁶⁷⁸⁹")
    return f"{mantissa}·10{str(int(exponent)).translate(sup)}"


def _check_price_rows(text: str, campaign: str, columns: str, rates) -> dict:
    """Each quoted rate's row of the price table (its label, then ``columns``) holds the
    core-hours per point and for the grid that drumlmp estimate gives at 32 ranks, and the
    page quotes the range per point; returns the last estimate."""
    from drumlmp.estimate import estimate

    per_point = []
    for rate, label in rates:
        result = estimate(str(ROOT / "runs" / "campaigns" / campaign), np=32, rate=rate)
        point = result["runs"][0]["core_hours"]
        per_point.append(point)
        row = f"| {label} |{columns}"
        line = next(ln for ln in text.splitlines() if ln.startswith(row))
        assert f"| {point:.0f} | {_power(result['total']['core_hours'])} |" in line, line
    assert f"**{per_point[0]:.0f}–{per_point[-1]:.0f} core-hours per point**" in text
    return result


def test_the_full_scale_price_is_what_estimate_says_at_each_quoted_rate():
    text = (ROOT / "docs" / "paper.md").read_text(encoding="utf-8")
    result = _check_price_rows(text, "paper-periodic-full.toml", "",
                               ((3.76e6, "3.76 M"), (3.24e6, "3.24 M"), (3.01e6, "3.01 M")))
    grains = result["runs"][0]["grains"]
    steps = result["runs"][0]["steps"]
    assert f"{grains:,}".replace(",", " ") + f" grains × {steps / 1e7:.2f}·10⁷ steps" in text
    # the quoted rates are paper_rates.json's, in grain-steps
    rates = json.loads((RESULTS / "paper_rates.json").read_text())["full_scale"][
        "grain_steps_per_core_second"]
    assert [f"{rates[k] / 1e6:.2f}" for k in ("flowing_1_rank", "flowing_2_ranks_per_core",
                                              "campaign_median")] == ["3.76", "3.24", "3.01"]


def test_the_softened_full_scale_price_is_what_estimate_says():
    """The k_n = 6e4 rows of docs/paper.md's full-scale price, recomputed."""
    text = (ROOT / "docs" / "paper.md").read_text(encoding="utf-8")
    result = _check_price_rows(text, "paper-periodic-full-kn6e4.toml", " 6·10⁴, 4.55·10⁻⁴ |",
                               ((3.76e6, "3.76 M"), (3.58e6, "3.58 M"), (3.01e6, "3.01 M")))
    bench = json.loads((RESULTS / "mpi_reduced-R60.json").read_text())
    assert f"{bench['grain_steps_per_cpu_s_1_rank_median'] / 1e6:.2f}" == "3.58"
    steps = result["runs"][0]["steps"]
    assert f"{steps / 1e6:.2f}·10⁶ steps" in text


def test_the_r60_rate_per_cpu_second_is_its_committed_cpu_time():
    """3.53 M grain-steps per CPU second: 187 000 steps x 50 112 grains over the run's CPU."""

    run = next((RESULTS / "campaign_runs" / "probe-R60-kn6e4").glob("omega0.007746-*"))
    cpu = json.loads((run / "cpu_time.json").read_text())["cpu_s"]
    record = json.loads((run / "equilibrate.steady.json").read_text())
    summary = json.loads((run / "summary.json").read_text())
    dt = 4.545454545454545e-4
    steps = round(10.0 / dt) + record["step"] + round(40.0 / dt)  # settle, equilibrate, production
    grains = summary["n_grains"]
    assert steps == 187000 and grains == 50112
    text = (ROOT / "docs" / "paper.md").read_text(encoding="utf-8")
    assert f"{steps * grains / cpu / 1e6:.2f} M grain-steps\nper CPU second" in text


def test_the_extrapolated_protocol_price_is_what_estimate_says():
    """docs/paper.md's extrapolation: the A = 0.2 R = 60 d decay time of the overall angle
    (surge_fits.json, the wall-frame probe at Fr = 1e-2 and its continuations) times
    sqrt(142/60), three of them
    rounded to 500 tau; 60 + 500 + 200 tau at k_n = 6e4 on 561 366 grains at 3.58e6
    grain-steps/s is what the page quotes."""
    from drumlmp.estimate import estimate

    fits = json.loads((RESULTS / "surge_fits.json").read_text())["runs"]
    probe = next(f for f in fits if f["chain"][0].startswith("probe-R60-wall-kn6e4/"))
    tau = probe["overall_angle"]["tau"]
    text = (ROOT / "docs" / "paper.md").read_text(encoding="utf-8")
    assert f"{tau:.0f} τ at R = 60 d becomes {tau * math.sqrt(142 / 60):.0f} τ" in text
    assert round(3 * tau * math.sqrt(142 / 60), -2) == 500
    cost = estimate("paper-periodic", {"cohesion.A": 0.2, "contact.kn": 6e4,
                                       "numerics.dt": 4.545454545454545e-4,
                                       "contact.gamma_n": 27.386, "stages.equilibrate": 500.0,
                                       "stages.production": 200.0}, rate=3.58e6)
    assert f"\n{cost['runs'][0]['core_hours']:.0f} core-hours per point. That rests" in text
