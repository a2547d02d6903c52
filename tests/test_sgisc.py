"""IMO second-generation parametric-roll Level 1 check (MSC.1/Circ.1627): dGM1 on both routes against
independent calculations, R_PR from its formula, the verdict against KG, the constants file, bad input."""

import math

import numpy as np
import pytest

from shiproll.descriptions.files import hull_loading_file
from shiproll.descriptions.hull import HullOffsets, box_barge, wigley_hull
from shiproll.descriptions.presets import preset_path
from shiproll.descriptions.sgisc import load_parametric_roll_constants
from shiproll.errors import ShiprollInputError
from shiproll.models.hydrostatics import hydrostatics
from shiproll.studies.hull import gm_along_wave
from shiproll.studies.sgisc import midship_coefficient, parametric_roll_level1

S_W = 0.0167  # the Level 1 wave steepness as published (the data file must hold it)


@pytest.fixture(scope="module")
def trawler():
    return hull_loading_file(preset_path("trawler-hull"))


def tumblehome_hull(length=20.0):
    """Vertical sides 6 m apart up to z = 2 m, closing in to 4 m at the deck z = 3 m."""
    x = np.linspace(0.0, length, 11)
    section = (np.array([0.0, 2.0, 3.0]), np.array([3.0, 3.0, 2.0]))
    return HullOffsets(x, tuple(section for _ in x), name="tumblehome box", source="test")


def test_the_constants_file_holds_the_published_values_each_with_a_source():
    c = load_parametric_roll_constants()
    assert c.wave_steepness == S_W and c.wave_length_ratio == 1.0 and c.crest_spacing == 0.1
    assert c.draft_change_fraction == 0.5 and c.full_load_draft_fraction == 0.25
    assert c.simplified_route_reserve_ratio == 1.0
    assert set(c.sources) == set(c.checked) and all("MSC.1/Circ.1627" in s for s in c.sources.values())


def test_r_pr_from_the_midship_coefficient_and_the_bilge_keel_area():
    c = load_parametric_roll_constants()
    length, breadth = 100.0, 20.0
    area = 0.02 * length * breadth  # 100 A_k / (L B) = 2
    assert c.standard_r_pr(0.97, area, length, breadth) == pytest.approx(0.17 + 0.425 * 2, abs=1e-12)
    assert c.standard_r_pr(0.95, area, length, breadth) == pytest.approx(0.17 + (10.625 * 0.95 - 9.775) * 2, abs=1e-12)
    assert c.standard_r_pr(0.93, area, length, breadth) == pytest.approx(0.17, abs=1e-12)
    assert c.standard_r_pr(0.97, 0.0, length, breadth) == pytest.approx(0.17, abs=1e-12)
    # 100 A_k / (L B) is not taken above 4: the cap meets the sharp-bilge value 1.87
    assert c.standard_r_pr(0.99, 3 * area, length, breadth) == pytest.approx(0.17 + 0.425 * 4, abs=1e-12)
    assert c.standard_r_pr(0.99, 3 * area, length, breadth) == pytest.approx(c.standard_r_pr(0.5, 0.0, 1, 1, True))
    assert c.standard_r_pr(0.5, 0.0, length, breadth, sharp_bilge=True) == 1.87
    # continuous at C_m = 0.96
    assert c.standard_r_pr(0.96 - 1e-12, area, length, breadth) == pytest.approx(c.standard_r_pr(0.96, area, length, breadth))


def test_midship_coefficient_of_the_box_and_the_wigley_hull():
    assert midship_coefficient(box_barge(20.0, 6.0, 3.0), 1.5) == pytest.approx(1.0, abs=1e-12)
    x = np.linspace(0.0, 20.0, 5)
    raised = HullOffsets(x, tuple((np.array([0.5, 3.5]), np.array([3.0, 3.0])) for _ in x))  # keel 0.5 m up
    assert midship_coefficient(raised, 2.0) == pytest.approx(1.0, abs=1e-12)
    # Wigley midship section y = (B/2)(1 - ((T - z)/T)^2): area (2/3) B T
    assert midship_coefficient(wigley_hull(100.0, 10.0, 6.25), 6.25) == pytest.approx(2.0 / 3.0, rel=2e-3)


def test_a_wall_sided_box_has_no_gm_variation_on_the_simplified_route():
    ds = parametric_roll_level1(box_barge(20.0, 6.0, 3.0), 2.0, 1.5)
    assert str(ds["method"].values) == "simplified"
    assert float(ds["reserve_ratio"]) == pytest.approx(1.0, abs=1e-12)  # wall sides: the rule's equality
    assert float(ds["delta_gm1"]) == pytest.approx(0.0, abs=1e-12)
    assert not bool(ds["vulnerable"])
    # the drafts: d +- L S_W / 2 (neither bound acts here)
    assert float(ds["d_h"]) == pytest.approx(1.5 + 20.0 * S_W / 2, abs=1e-12)
    assert float(ds["d_l"]) == pytest.approx(1.5 - 20.0 * S_W / 2, abs=1e-12)


def test_the_drafts_bounded_by_the_depth_and_the_full_load_draft():
    box = box_barge(20.0, 6.0, 3.0)
    near_deck = parametric_roll_level1(box, 2.0, 2.9)
    assert float(near_deck["d_h"]) == pytest.approx(3.0, abs=1e-12)  # min(D - d, L S_W / 2) = D - d
    light = parametric_roll_level1(box, 1.0, 0.6, full_load_draft=2.0)
    assert float(light["d_l"]) == pytest.approx(0.25 * 2.0, abs=1e-12)  # d - (d - 0.25 d_full)


def test_delta_gm1_of_the_wigley_hull_against_its_analytic_waterplanes():
    length, breadth, t = 100.0, 10.0, 6.25
    d = 5.0
    ds = parametric_roll_level1(wigley_hull(length, breadth, t), 4.0, d)
    assert str(ds["method"].values) == "simplified"
    d_h, d_l = d + length * S_W / 2, d - length * S_W / 2
    assert float(ds["d_h"]) == pytest.approx(d_h) and float(ds["d_l"]) == pytest.approx(d_l)

    def g(z):
        return 1.0 - ((t - z) / t) ** 2

    def inertia(z):  # (2/3) int y^3 dx, int (1 - (2 xi / L)^2)^3 dxi = 16 L / 35
        return (2.0 / 3.0) * (breadth / 2) ** 3 * g(z) ** 3 * 16.0 * length / 35.0

    volume = breadth * (2.0 * length / 3.0) * (d - (t**3 - (t - d) ** 3) / (3 * t**2))
    expected = (inertia(d_h) - inertia(d_l)) / (2 * volume)
    assert float(ds["volume"]) == pytest.approx(volume, rel=2e-3)
    assert float(ds["delta_gm1"]) == pytest.approx(expected, rel=3e-3)


def test_delta_gm1_of_the_trawler_against_the_hydrostatics_at_d_h_and_d_l(trawler):
    ds = parametric_roll_level1(trawler.offsets, trawler.kg, displacement=trawler.displacement, density=trawler.density)
    calm = hydrostatics(trawler.offsets, trawler.kg, displacement=trawler.displacement, density=trawler.density)
    length = trawler.offsets.length
    d_h, d_l = calm["draft"] + length * S_W / 2, calm["draft"] - length * S_W / 2
    i_h = hydrostatics(trawler.offsets, trawler.kg, draft=d_h)["i_t"]
    i_l = hydrostatics(trawler.offsets, trawler.kg, draft=d_l)["i_t"]
    assert str(ds["method"].values) == "simplified" and float(ds["reserve_ratio"]) > 1  # flared sides
    assert float(ds["delta_gm1"]) == pytest.approx((i_h - i_l) / (2 * calm["volume"]), rel=1e-12)
    assert float(ds["gm"]) == pytest.approx(calm["gm"], rel=1e-12)
    assert float(ds["ratio"]) == pytest.approx((i_h - i_l) / (2 * calm["volume"]) / calm["gm"], rel=1e-12)
    assert float(ds["delta_gm1"]) > 0  # the flared waterplane grows with the draft


def test_the_alternative_route_where_the_sides_close_in():
    hull = tumblehome_hull()
    d, kg = 1.8, 2.0
    ds = parametric_roll_level1(hull, kg, d)
    # (V_D - V) / (A_W (D - d)) = (6 x 0.2 + 5 x 1) / (6 x 1.2) per metre of length
    assert float(ds["reserve_ratio"]) == pytest.approx(6.2 / 7.2, rel=1e-9)
    assert str(ds["method"].values) == "alternative"
    wave = gm_along_wave(hull, kg, 20.0, 20.0 * S_W, 10, draft=d)
    np.testing.assert_allclose(wave["crest_x"].values, np.arange(10) * 2.0)  # every 0.1 L
    gm = wave["gm"].values
    assert float(ds["delta_gm1"]) == pytest.approx((gm.max() - gm.min()) / 2, rel=1e-12)
    assert float(ds["gm_max"]) == pytest.approx(gm.max()) and float(ds["gm_min"]) == pytest.approx(gm.min())
    # the waterline crosses the knuckle at z = 2 m on the crest: the wave changes GM
    assert float(ds["delta_gm1"]) > 1e-3
    with pytest.raises(ShiprollInputError, match="route.*simplified"):
        parametric_roll_level1(hull, kg, d, route="simplified")


def _reads_not_vulnerable(verdict) -> bool:
    """True when a verdict says 'not vulnerable' (False or 0); a True, an 'undetermined' or a NaN does not."""
    value = np.asarray(verdict).item()
    if isinstance(value, str):
        return value.strip().lower() in ("false", "0", "not vulnerable", "pass")
    return value == 0  # False == 0; NaN == 0 is False


def test_a_wave_without_a_balance_never_reads_not_vulnerable(monkeypatch):
    """The tumblehome box passes on the alternative route (dGM1 / GM about 0.003 against R_PR 0.17).
    With the heave-pitch balance made to fail at one crest position (the crest amidships, as a wave
    too steep for the loading would), dGM1 is unknown: the verdict must not be a pass, and the
    problem is recorded. Written to hold whether a failed balance reads 'vulnerable' or
    'undetermined'."""
    from shiproll.studies import hull as hull_study
    from shiproll.studies.sgisc import level1_against_kg

    hull, kg, d = tumblehome_hull(), 2.0, 1.8
    balanced = parametric_roll_level1(hull, kg, d)
    assert str(balanced["method"].values) == "alternative" and _reads_not_vulnerable(balanced["vulnerable"])
    real = hull_study.gm_on_wave

    def no_balance_amidships(offsets, kg, wave, *args, **kwargs):
        return math.nan if abs(wave.crest_x - 10.0) < 1e-9 else real(offsets, kg, wave, *args, **kwargs)

    monkeypatch.setattr(hull_study, "gm_on_wave", no_balance_amidships)
    ds = parametric_roll_level1(hull, kg, d)
    assert not _reads_not_vulnerable(ds["vulnerable"])
    assert "no balance" in ds.attrs["problems"] and "10 m" in ds.attrs["problems"]
    against = level1_against_kg(hull, [1.9, 2.0], draft=d)
    flags = against["vulnerable"].sel(route="alternative").values
    assert not any(_reads_not_vulnerable(v) for v in flags)
    # the KGs left undetermined are named, as at Level 2
    named = against.attrs["undetermined_kgs_alternative"]
    assert named == (", ".join(f"{k:g} m" for k, f in zip([1.9, 2.0], flags) if f == -1.0) or "none")
    assert "2 m" in named


def test_the_alternative_route_asked_for_on_a_flared_hull_is_smaller_than_the_simplified(trawler):
    args = (trawler.offsets, trawler.kg, None, trawler.displacement, trawler.density)
    simple = parametric_roll_level1(*args)
    alternative = parametric_roll_level1(*args, route="alternative")
    assert str(alternative["method"].values) == "alternative"
    assert 0 < float(alternative["delta_gm1"]) < float(simple["delta_gm1"])  # the simplified route is conservative


def test_the_verdict_flips_at_the_kg_where_dgm1_over_gm_reaches_r_pr(trawler):
    calm = hydrostatics(trawler.offsets, trawler.kg, displacement=trawler.displacement, density=trawler.density)
    km = calm["kb"] + calm["bm"]
    keel = 0.01 * trawler.offsets.length * 6.2  # 100 A_k / (L B) about 1
    base = parametric_roll_level1(trawler.offsets, trawler.kg, displacement=trawler.displacement,
                                  density=trawler.density, bilge_keel_area=keel, midship_coefficient_value=0.98)
    r_pr = float(base["r_pr"])
    assert r_pr == pytest.approx(0.17 + 0.425 * 100 * keel / (trawler.offsets.length * float(base["breadth"])))
    kg_critical = km - float(base["delta_gm1"]) / r_pr
    verdicts = [bool(parametric_roll_level1(trawler.offsets, kg, displacement=trawler.displacement, density=trawler.density,
                                            bilge_keel_area=keel, midship_coefficient_value=0.98)["vulnerable"])
                for kg in (kg_critical - 0.01, kg_critical + 0.01)]
    assert verdicts == [False, True]


def test_the_constants_and_their_sources_go_with_the_result(trawler):
    ds = parametric_roll_level1(trawler.offsets, trawler.kg, displacement=trawler.displacement)
    assert "MSC.1/Circ.1627" in ds.attrs["criteria"] and ds.attrs["criteria"].endswith("Level 1")
    assert ds.attrs["constants_checked_against_the_circular"].startswith("no:")
    assert "0.0167" in ds.attrs["source_wave_steepness"]
    assert all(ds[v].attrs.get("units") for v in ("delta_gm1", "gm", "d_h", "d_l", "length", "depth"))


@pytest.mark.parametrize("kwargs,words", [
    ({"draft": 3.5}, ("draft", "depth 3")),
    ({"draft": 1.5, "full_load_draft": 3.5}, ("full_load_draft", "3.5")),
    ({"draft": 0.3, "full_load_draft": 2.0}, ("full_load_draft", "d_full <")),
    ({"draft": 1.5, "bilge_keel_area": -1.0}, ("bilge_keel_area", "-1.0")),
    ({"draft": 1.5, "bilge_keel_area": 500.0}, ("bilge_keel_area", "L B")),
    ({"draft": 1.5, "midship_coefficient_value": 1.2}, ("midship_coefficient", "1.2")),
    ({"draft": 1.5, "midship_coefficient_value": 0.0}, ("midship_coefficient", "0.0")),
    ({"draft": 1.5, "route": "fast"}, ("route", "fast")),
])
def test_bad_input_is_a_one_line_error_naming_the_key(kwargs, words):
    with pytest.raises(ShiprollInputError) as info:
        parametric_roll_level1(box_barge(20.0, 6.0, 3.0), 2.0, **kwargs)
    message = str(info.value)
    assert "\n" not in message and all(w in message for w in words), message


def test_a_loading_without_positive_gm_is_refused():
    with pytest.raises(ShiprollInputError, match="kg"):
        parametric_roll_level1(box_barge(20.0, 6.0, 3.0), 2.8, 1.5)  # KM = 0.75 + 36 / 18 = 2.75 m


@pytest.mark.parametrize("edit,words", [
    (lambda s: s.replace("value = 0.0167", "value = \"0.0167\""), ("[wave_steepness] value", "expected a number")),
    (lambda s: s.replace("sharp_bilge = 1.87\n", ""), ("[r_pr]", "sharp_bilge")),
    (lambda s: s.replace("[crest_spacing]\n", "[crest_spacing]\nvalue_ = 1\n").replace("value = 0.1\n", ""),
     ("[crest_spacing]", "'value'")),
    (lambda s: s.replace("cm_lower = 0.94", "cm_lower = 0.97"), ("cm_lower", "0.97")),
])
def test_a_broken_constants_file_names_the_key(tmp_path, edit, words):
    from shiproll.descriptions.sgisc import default_constants_path

    path = tmp_path / "c.toml"
    path.write_text(edit(default_constants_path().read_text()))
    with pytest.raises(ShiprollInputError) as info:
        load_parametric_roll_constants(path)
    assert "\n" not in str(info.value) and all(w in str(info.value) for w in words), str(info.value)


def test_level1_against_kg_finds_where_the_loading_becomes_vulnerable():
    """On the simplified route dGM1 does not depend on KG, so the critical KG is KM - dGM1 / R_PR
    (KM = KB + BM of the hydrostatics); the sweep's interpolated crossing finds it."""
    from shiproll.studies.sgisc import level1_against_kg

    loading = hull_loading_file(preset_path("trawler-hull"))
    kgs = np.linspace(2.55, 2.8, 26)
    ds = level1_against_kg(loading.offsets, kgs, displacement=loading.displacement)
    simplified = ds["ratio"].sel(route="simplified").values
    assert np.all(np.diff(simplified) > 0)  # GM falls as G rises
    one = parametric_roll_level1(loading.offsets, loading.kg, displacement=loading.displacement, route="simplified")
    statics = hydrostatics(loading.offsets, loading.kg, displacement=loading.displacement)
    km = statics["kb"] + statics["bm"]
    expected = km - float(one["delta_gm1"]) / float(one["r_pr"])
    assert ds.attrs["critical_kg_simplified"] == pytest.approx(expected, abs=2e-3)
    flips = ds["vulnerable"].sel(route="simplified").values
    assert flips[0] == 0 and flips[-1] == 1
    with pytest.raises(ShiprollInputError, match="kgs"):
        level1_against_kg(loading.offsets, [2.7], displacement=loading.displacement)


def _one_crest_without_balance(monkeypatch, pick):
    """gm_along_wave with the crest position ``pick(gm)`` lacking a balance (NaN), as a failed balance leaves it."""
    import shiproll.studies.sgisc as level1

    def patched(*args, **kwargs):
        ds = gm_along_wave(*args, **kwargs)
        gm = ds["gm"].values.copy()
        gm[pick(gm)] = np.nan
        out = ds.copy()
        out["gm"] = (ds["gm"].dims, gm, ds["gm"].attrs)
        out.attrs["problems"] = "no balance in heave and pitch with the crest at one position (test)"
        return out

    monkeypatch.setattr(level1, "gm_along_wave", patched)


def test_a_crest_position_without_balance_cannot_read_safe(monkeypatch, trawler):
    """Alternative route with one crest position lacking a balance: dGM1 over the others is a lower
    bound. Where it is below R_PR the missing position decides (undetermined, flag -1), never "not
    vulnerable"; where it is already above R_PR the loading is vulnerable whatever the missing GM is."""
    kwargs = dict(displacement=trawler.displacement, density=trawler.density, route="alternative")
    safe = parametric_roll_level1(trawler.offsets, trawler.kg, **kwargs)
    tender = parametric_roll_level1(trawler.offsets, 3.05, **kwargs)
    assert str(safe["verdict"].values) == "not vulnerable" and str(tender["verdict"].values) == "vulnerable"
    middle = lambda gm: int(np.argsort(gm)[gm.size // 2])  # neither the largest nor the smallest GM  # noqa: E731
    _one_crest_without_balance(monkeypatch, middle)
    open_ = parametric_roll_level1(trawler.offsets, trawler.kg, **kwargs)
    assert str(open_["verdict"].values) == "undetermined" and int(open_["vulnerable"]) == -1
    assert float(open_["delta_gm1"]) == pytest.approx(float(safe["delta_gm1"]), rel=1e-12)  # the range is unchanged
    assert "no balance" in open_.attrs["problems"]
    shown = parametric_roll_level1(trawler.offsets, 3.05, **kwargs)
    assert str(shown["verdict"].values) == "vulnerable" and int(shown["vulnerable"]) == 1
