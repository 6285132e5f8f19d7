"""The module against the CLI and its documented shapes: the same scene
renders the CLI's EXR bitwise (read by OpenEXR, not by twopass), saved
solutions round-trip, view factors are the CLI's JSON, errors name their
file and line."""

import json
import subprocess

import numpy as np
import OpenEXR
import pytest

import twopass
from conftest import CORNELL, ROOT


def read_exr(path):
    with OpenEXR.File(str(path)) as f:
        return np.array(f.channels()["RGB"].pixels, dtype=np.float32)


def test_the_cornell_box_renders_the_clis_exr_bitwise(cli, cornell, tmp_path):
    out = tmp_path / "cornell.exr"
    subprocess.run([cli, "render", CORNELL, "-o", out, "--quiet"], check=True)
    want = read_exr(out)
    got = cornell.render(quiet=True)
    assert got.shape == want.shape == (256, 256, 3)
    assert got.dtype == np.float32
    assert np.array_equal(got, want), f"largest difference {np.abs(got - want).max()}"


def test_render_settings_and_sizes_are_the_clis(cli, cornell, tmp_path):
    out = tmp_path / "small.exr"
    flags = ["--width", "48", "--height", "32", "--spp", "4", "--direct-samples", "4"]
    subprocess.run([cli, "render", CORNELL, "-o", out, "--quiet", *flags], check=True)
    got = cornell.render(width=48, height=32, spp=4, direct_samples=4, quiet=True)
    assert got.shape == (32, 48, 3)
    assert np.array_equal(got, read_exr(out))
    # The diffuse-only frame: one sample a pixel, no specular part.
    out = tmp_path / "diffuse.exr"
    subprocess.run([cli, "render", CORNELL, "-o", out, "--quiet", "--diffuse-only"], check=True)
    assert np.array_equal(cornell.render(diffuse_only=True, quiet=True), read_exr(out))


def test_a_saved_solution_renders_the_same_image(cornell, cornell_tpsol):
    loaded = twopass.load_solution(cornell_tpsol)
    assert loaded.camera == cornell.camera
    camera = twopass.Camera(eye=[278, 273, -500], target=[278, 200, 0], width=40, height=30)
    a = cornell.render(camera=camera, spp=4, quiet=True)
    b = loaded.render(camera=camera, spp=4, quiet=True)
    assert a.shape == (30, 40, 3)
    assert np.array_equal(a, b)


def test_arrays_have_the_documented_shapes(cornell):
    b = cornell.vertex_radiosity
    assert b.dtype == np.float32 and b.ndim == 2 and b.shape[1] == 3
    assert b.shape[0] == cornell.report["n_vertices"]
    assert np.all(np.isfinite(b)) and b.max() > 0


def test_settings_are_the_scene_files_keys(cornell):
    scene = twopass.load(CORNELL)
    assert scene.settings["render"]["spp"] >= 1
    assert set(scene.settings) == {"mesh", "hemicube", "solver", "raycast", "render"}
    with pytest.raises(twopass.Error, match="`seed` is a setting of hemicube and render"):
        scene.solve(seed=3)
    with pytest.raises(twopass.Error, match="unknown setting `bogus`"):
        scene.solve(bogus=1)
    with pytest.raises(twopass.Error, match="invalid setting `spp` = 5"):
        cornell.render(spp=5, quiet=True)
    with pytest.raises(twopass.Error, match="invalid setting `spp` = 5"):
        cornell.render(render={"spp": 5}, quiet=True)
    with pytest.raises(TypeError, match="as a dict"):
        scene.solve(render=3)


def test_view_factors_are_the_clis(cli, tmp_path):
    objs = sorted((ROOT / "examples" / "cornell-box").glob("*.obj"))
    assert len(objs) == 6
    out = subprocess.run(
        [cli, "viewfactors", *objs, "--format", "json", "--quiet", "--subdivisions", "8"],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    want = json.loads(out)
    vf = twopass.view_factors(objs, subdivisions=8)
    assert vf.names == [s["name"] for s in want["surfaces"]]
    n = len(vf.names)
    assert vf.matrix.shape == (n, n) and vf.matrix.dtype == np.float64
    assert np.array_equal(vf.matrix, np.array(want["F"]))
    assert np.allclose(vf.matrix.sum(axis=1), vf.closure)


def test_errors_name_the_file_and_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[camera]\neye = [0, 0, 0]\nwidth = = 3\n")
    with pytest.raises(twopass.Error) as e:
        twopass.load(bad)
    assert (e.value.path, e.value.line) == (str(bad), 3)
    assert str(e.value).startswith(f"{bad}:3:")
    with pytest.raises(twopass.Error) as e:
        twopass.load(tmp_path / "missing.toml")
    assert e.value.path == str(tmp_path / "missing.toml")
    assert e.value.line is None
    with pytest.raises(twopass.Error) as e:
        twopass.load_solution(bad)
    assert e.value.path == str(bad)


def test_illuminance_is_the_clis(cli, cornell_tpsol, tmp_path):
    pts = tmp_path / "grid.pts"
    points = np.array([[100.0, 50.0, 100.0], [278.0, 1.0, 280.0], [450.0, 300.0, 200.0]])
    normals = np.array([[0.0, 1.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])
    pts.write_text("".join(" ".join(map(str, [*p, *d])) + "\n" for p, d in zip(points, normals)))
    out = tmp_path / "lux.json"
    subprocess.run([cli, "illuminance", cornell_tpsol, "--points", pts, "-o", out, "--quiet"], check=True)
    want = json.loads(out.read_text())
    rows = want["sensors"] if "sensors" in want else want["rows"]
    got = twopass.load_solution(cornell_tpsol).illuminance(points, normals)
    assert got.shape == (3,) and got.dtype == np.float64
    assert np.allclose(got, [r["lux"] for r in rows], rtol=1e-9, atol=0)
    with pytest.raises(ValueError, match=r"\(n, 3\)"):
        twopass.load_solution(cornell_tpsol).illuminance(points[:, :2], normals[:, :2])
    with pytest.raises(twopass.Error, match="sensor 1"):
        twopass.load_solution(cornell_tpsol).illuminance(points, np.array([[0, 1, 0], [0, 0, 0], [1, 0, 0]], float))


DAYLIGHT = ROOT / "tests" / "data" / "daylight"


def test_annual_is_the_clis(cli, tmp_path):
    scene, epw, pts = DAYLIGHT / "sidelit.toml", DAYLIGHT / "chicago_ohare_tmy3.epw", DAYLIGHT / "sidelit.pts"
    out = tmp_path / "annual"
    subprocess.run([cli, "annual", scene, "--weather", epw, "--points", pts, "-o", out, "--quiet"], check=True)
    want = json.loads((out / "metrics.json").read_text())
    year = twopass.annual(twopass.load(scene), epw, pts, quiet=True)
    n_hours = want["hours"]
    assert year.illuminance.shape == year.direct_sun.shape == (100, n_hours)
    assert year.illuminance.dtype == year.direct_sun.dtype == np.float32
    assert year.illuminance.flags.c_contiguous and year.direct_sun.flags.c_contiguous
    for key in ["DA300", "UDI100_2000", "direct_sun_hours", "sDA300_50", "ASE1000_250", "occupied_hours", "blinds"]:
        assert year.metrics[key] == want[key], key
    assert year.basis["n_bins"] == want["sky_bins"]
    lines = (out / "illuminance.csv").read_text().splitlines()
    assert lines[0].split(",")[4:] == year.hours
    assert year.hours[0] == "01-01 01"
    rows = [line.split(",")[4:] for line in lines[1:]]
    assert rows == [[f"{e:.1f}" for e in row.tolist()] for row in year.illuminance]
    print(
        f"annual: {year.illuminance.shape}, sDA300/50 {year.metrics['sDA300_50']} %, "
        f"ASE1000,250 {year.metrics['ASE1000_250']} %, occupied {year.metrics['occupied_hours']} h, "
        f"mean {year.illuminance.mean():.1f} lx"
    )
    # The sensors as an (n, 6) array and the scene as its path: the same year.
    again = twopass.annual(scene, epw, np.loadtxt(pts), quiet=True)
    assert np.array_equal(again.illuminance, year.illuminance)
    assert np.array_equal(again.direct_sun, year.direct_sun)


def test_annual_errors_name_the_file_and_line(tmp_path):
    scene, epw = DAYLIGHT / "sidelit.toml", DAYLIGHT / "chicago_ohare_tmy3.epw"
    bad = tmp_path / "bad.pts"
    bad.write_text("0 1 0 0 1 0\n0 1 0 0 1\n")
    with pytest.raises(twopass.Error) as e:
        twopass.annual(scene, epw, bad, quiet=True)
    assert (e.value.path, e.value.line) == (str(bad), 2)
    with pytest.raises(twopass.Error) as e:
        twopass.annual(scene, tmp_path / "missing.epw", DAYLIGHT / "sidelit.pts", quiet=True)
    assert e.value.path == str(tmp_path / "missing.epw")
    with pytest.raises(twopass.Error, match="sky_subdivision"):
        twopass.annual(scene, epw, DAYLIGHT / "sidelit.pts", sky_subdivision=3)
    with pytest.raises(ValueError, match=r"\(n, 6\)"):
        twopass.annual(scene, epw, np.zeros((2, 3)))
