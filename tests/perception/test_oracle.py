"""Oracle perception: its noise statistics match its parameters (seeded), visibility, the noise
file's round trip and bad-file errors, and the fit recovering known parameters."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from pgswarm.errors import ConfigError
from pgswarm.perception.camera import CameraIntrinsics
from pgswarm.perception.oracle import (
    NOISE_MODEL_PATH,
    BrickBand,
    LocalizationNoise,
    NoiseModel,
    OraclePerception,
    fit_noise_model,
)
from pgswarm.perception.pipeline import camera_pose_in_world

K = CameraIntrinsics.from_fovy(42.0, 320, 240)


def _model(tau: float = 0.0, miss: float = 0.25) -> NoiseModel:
    return NoiseModel(
        LocalizationNoise(position_std=0.02, yaw_std=0.03, correlation_time=tau),
        (
            BrickBand(0.4, 1.0, 0.004, miss, 10),
            BrickBand(1.0, 2.0, 0.01, 0.5, 10),
        ),
        {"test": True},
    )


def test_pose_noise_has_the_model_std_and_correlation() -> None:
    for tau in (0.0, 1.0):
        oracle = OraclePerception(_model(tau), seed=3)
        truth = np.array([0.5, -0.25, 3.0])
        errors = np.array([oracle.pose(truth, 0.2 * i) - truth for i in range(6000)])
        errors[:, 2] = (errors[:, 2] + math.pi) % (2 * math.pi) - math.pi
        std = errors.std(axis=0)
        np.testing.assert_allclose(std, [0.02, 0.02, 0.03], rtol=0.12 if tau else 0.05)
        c = errors[:, 0] - errors[:, 0].mean()
        rho = float(c[:-1] @ c[1:] / (c @ c))
        assert rho == pytest.approx(math.exp(-0.2 / tau) if tau else 0.0, abs=0.05)


def test_same_seed_same_noise_other_seed_other_noise() -> None:
    truth = np.zeros(3)
    a = [OraclePerception(_model(1.0), seed=(7, 1)).pose(truth, 0.0) for _ in range(2)]
    b = OraclePerception(_model(1.0), seed=(7, 2)).pose(truth, 0.0)
    np.testing.assert_array_equal(a[0], a[1])
    assert not np.allclose(a[0], b)


def test_bricks_in_view_miss_rate_and_std_match_the_band() -> None:
    pose = np.array([0.0, 0.0, 0.0])
    pan, tilt = 0.0, 0.7
    r, p = camera_pose_in_world(pose, pan, tilt)
    # A brick on the floor where the optical axis meets it: range ~0.75 m, band 0.4-1.0.
    axis = r[:, 2]
    centre = p + axis * (0.0096 - p[2]) / axis[2]
    behind = np.array([-0.8, 0.0, 0.0096])
    oracle = OraclePerception(_model(miss=0.25), seed=11)
    seen, offsets = 0, []
    n = 4000
    for _ in range(n):
        out = oracle.bricks(pose, pan, tilt, {"red_0": centre, "blue_9": behind}, K)
        assert all(o.color == "red" for o in out)
        seen += len(out)
        offsets += [o.position[:2] - centre[:2] for o in out]
        assert all(o.position[2] == centre[2] for o in out)
    assert seen / n == pytest.approx(0.75, abs=0.03)
    np.testing.assert_allclose(np.std(offsets, axis=0), [0.004, 0.004], rtol=0.08)


def test_bricks_beyond_every_band_are_not_reported() -> None:
    model = NoiseModel(_model().localization, (BrickBand(0.4, 0.6, 0.004, 0.0),))
    pose = np.zeros(3)
    r, p = camera_pose_in_world(pose, 0.0, 0.7)
    axis = r[:, 2]
    centre = p + axis * (0.0096 - p[2]) / axis[2]  # ~0.75 m away
    assert OraclePerception(model).bricks(pose, 0.0, 0.7, {"red_0": centre}, K) == ()


def test_describe_names_the_oracle_and_its_parameters() -> None:
    oracle = OraclePerception(_model(), seed=(1, 2))
    info = oracle.describe()
    assert info["perception"] == "oracle" and info["seed"] == [1, 2]
    assert info["parameters"]["localization"]["position_std_m"] == 0.02
    tick = oracle.tick(np.zeros(3), 0.0)
    assert tick.pose.shape == (3,) and tick.bricks == ()


def test_noise_file_round_trip(tmp_path: Path) -> None:
    model = _model(0.8)
    path = tmp_path / "noise.yaml"
    model.save(path)
    back = NoiseModel.load(path)
    assert back.localization == model.localization
    assert back.bricks == model.bricks
    assert back.provenance == {"test": True}


def test_shipped_noise_model_loads_with_provenance() -> None:
    model = NoiseModel.load()
    assert NOISE_MODEL_PATH.is_file()
    assert "fit-noise" in model.provenance["command"]
    assert model.localization.position_std > 0 and len(model.bricks) >= 2
    assert OraclePerception().describe()["noise_model"] == "noise_model.yaml"


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ("- 1\n", None),
        ("format: 9\n", "format"),
        ("format: 1\nlocalization: {position_std_m: 0.01, yaw_std_rad: 0.1}\n", "correlation_time"),
        (
            "format: 1\nlocalization: {position_std_m: -1, yaw_std_rad: 0.1, correlation_time_s: 1}\n",
            "position_std_m",
        ),
        (
            "format: 1\nlocalization: {position_std_m: 0.01, yaw_std_rad: 0.1, correlation_time_s: 1}\n"
            "bricks: [{range_m: [0.4, 1.0], position_std_m: 0.01, miss_rate: 1.5}]\n",
            "miss_rate",
        ),
        (
            "format: 1\nlocalization: {position_std_m: 0.01, yaw_std_rad: 0.1, correlation_time_s: 1}\n"
            "bricks: [{range_m: [0.4, 1.0], position_std_m: 0.01, miss_rate: 0.1},\n"
            "         {range_m: [1.2, 2.0], position_std_m: 0.01, miss_rate: 0.1}]\n",
            "bricks[1].range_m",
        ),
        (
            "format: 1\nlocalization: {position_std_m: 0.01, yaw_std_rad: 0.1, correlation_time_s: 1}\n"
            "bricks: [{range_m: [1.0, 0.4], position_std_m: 0.01, miss_rate: 0.1}]\n",
            "bricks[0].range_m",
        ),
        ("format: [\n", None),
    ],
)
def test_bad_noise_files_name_the_file_and_key(tmp_path: Path, text: str, key: str | None) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as err:
        NoiseModel.load(path)
    assert "bad.yaml" in str(err.value)
    if key is not None:
        assert key in str(err.value)


def test_missing_noise_file_is_a_config_error(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="cannot read"):
        NoiseModel.load(tmp_path / "none.yaml")


def test_fit_recovers_known_parameters() -> None:
    rng = np.random.default_rng(5)
    dt, tau, sigma = 0.2, 1.5, 0.015
    a = math.exp(-dt / tau)
    e = np.zeros((20000, 3))
    for i in range(1, len(e)):
        e[i] = a * e[i - 1] + math.sqrt(1 - a * a) * sigma * rng.standard_normal(3)
    ranges = rng.uniform(0.4, 2.0, 6000)
    detected = rng.random(6000) > np.where(ranges < 1.0, 0.1, 0.4)
    std = np.where(ranges < 1.0, 0.002, 0.006)
    err_xy = np.where(detected, np.hypot(*(std * rng.standard_normal((2, 6000)))), np.nan)
    model = fit_noise_model(
        e[:, :2], e[:, 2], dt, ranges, detected, err_xy, bands=(0.4, 1.0, 2.0), provenance={"x": 1}
    )
    assert model.localization.position_std == pytest.approx(sigma, rel=0.1)
    assert model.localization.yaw_std == pytest.approx(sigma, rel=0.1)
    assert model.localization.correlation_time == pytest.approx(tau, rel=0.15)
    near, far = model.bricks
    assert near.miss_rate == pytest.approx(0.1, abs=0.03)
    assert far.miss_rate == pytest.approx(0.4, abs=0.03)
    assert near.position_std == pytest.approx(0.002, rel=0.08)
    assert far.position_std == pytest.approx(0.006, rel=0.08)
    assert model.provenance == {"x": 1}


def test_fit_needs_samples() -> None:
    with pytest.raises(ConfigError):
        fit_noise_model(np.zeros((1, 2)), np.zeros(1), 0.2, np.zeros(0), np.zeros(0), np.zeros(0))


def test_brick_draws_do_not_depend_on_the_mapping_order() -> None:
    pose = np.zeros(3)
    r, p = camera_pose_in_world(pose, 0.0, 0.7)
    axis = r[:, 2]
    centre = p + axis * (0.0096 - p[2]) / axis[2]
    bricks = {
        "red_0": centre,
        "green_1": centre + np.array([0.0, 0.05, 0.0]),
        "white_2": centre - 0.05,
    }
    forward = OraclePerception(_model(), seed=4).bricks(pose, 0.0, 0.7, bricks, K)
    backward = OraclePerception(_model(), seed=4).bricks(
        pose, 0.0, 0.7, dict(reversed(list(bricks.items()))), K
    )
    assert [o.color for o in forward] == [o.color for o in backward]
    for a, b in zip(forward, backward, strict=True):
        np.testing.assert_array_equal(a.position, b.position)


def test_bricks_are_placed_through_the_noisy_pose_estimate() -> None:
    model = NoiseModel(LocalizationNoise(0.0, 0.0, 0.0), (BrickBand(0.4, 2.0, 0.0, 0.0),), {})
    pose = np.array([0.2, 0.1, 0.3])
    r, p = camera_pose_in_world(pose, 0.0, 0.7)
    axis = r[:, 2]
    centre = p + axis * (0.0096 - p[2]) / axis[2]
    # The robot believes it is 5 cm further along x and turned 0.1 rad more.
    estimate = pose + np.array([0.05, 0.0, 0.1])
    (seen,) = OraclePerception(model).bricks(pose, 0.0, 0.7, {"red_0": centre}, K, estimate)
    rel = centre[:2] - pose[:2]
    c, s = math.cos(0.1), math.sin(0.1)
    expected = estimate[:2] + np.array([[c, -s], [s, c]]) @ rel
    np.testing.assert_allclose(seen.position[:2], expected, atol=1e-12)
    (exact,) = OraclePerception(model).bricks(pose, 0.0, 0.7, {"red_0": centre}, K)
    np.testing.assert_allclose(exact.position, centre, atol=1e-12)
