"""Domain randomization: all off is the base renderer, every switch changes what it should and
only that, seeds reproduce, the writer records the switches, and the configs compose."""

from __future__ import annotations

import math
from pathlib import Path

import hydra
import numpy as np
import pytest
import yaml
from hydra import compose, initialize_config_dir

from pvhdet.errors import ConfigError, DatasetError
from pvhdet.simulator import DomainRandomization, FrameRenderer, build_scene, load_rig, synthesize
from pvhdet.simulator.body import ANKLE_HEIGHT, PART_MEMBERS, SPHERE_INDEX, pose_bodies, seat_height
from pvhdet.simulator.people import SITTING_RADIUS, STANDING_GAIT, STANDING_RADIUS
from pvhdet.simulator.randomization import SWITCHES
from pvhdet.simulator.sensor import sample_sensor
from pvhdet.simulator.solids import ShadowCasters, box
from pvhdet.simulator.views import part_shading
from pvhdet.simulator.world import sample_lighting
from tests.helpers import CONF, compose_cfg

RIG = load_rig("ring", 2)
SIZE = (180, 320)
PEOPLE = 30  # dense enough that people_postures finds standing and sitting people
# Switches that change colours only: silhouettes and boxes stay those of the base renderer.
COLOUR_ONLY = ("people_patterns", "light_sun", "light_sky", "light_shadows", "light_exposure") + tuple(s for s in SWITCHES if s.startswith("camera_"))
RING = dict(frames=2, image_scale=0.1, num_people=8, ring_cameras=2, workers=1, progress=False)


def _render(randomize: DomainRandomization, seed: int = 0):
    scene = build_scene(RIG, 2, seed, num_people=PEOPLE, texel=0.05, randomize=randomize)
    return FrameRenderer(scene, SIZE).render(1)


@pytest.fixture(scope="module")
def base():
    return _render(DomainRandomization())


def _tree(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def test_switches_all_off_is_the_base_renderer_and_keeps_the_old_parameters(tmp_path):
    plain = synthesize("ring", tmp_path / "plain", **RING)
    every_switch_off = {"preset": "full", **dict.fromkeys(SWITCHES, False)}
    overridden = synthesize("ring", tmp_path / "off", randomize=every_switch_off, **RING)
    assert _tree(overridden) == _tree(plain)
    marker = yaml.safe_load((plain / "synth.json").read_text())
    assert set(marker) == {"generator", "version", "rig", "frames", "image_scale", "seed", "num_people", "ring_cameras", "image_size"}


@pytest.mark.parametrize("switch", SWITCHES)
def test_each_switch_changes_the_images_and_colour_switches_keep_the_silhouettes(switch, base):
    one = _render(DomainRandomization(**{switch: True}))
    assert any((a != b).any() for a, b in zip(one.images, base.images)), f"{switch} changed nothing"
    if switch in COLOUR_ONLY:
        assert all(np.array_equal(a, b) for a, b in zip(one.masks, base.masks))
        np.testing.assert_array_equal(one.annotation.boxes, base.annotation.boxes)


def test_patterns_are_drawn_inside_the_silhouettes_only(base):
    patterned = _render(DomainRandomization(people_patterns=True))
    changed = 0
    for a, b, mask in zip(patterned.images, base.images, base.masks):
        diff = (a != b).any(-1)
        assert not (diff & (mask == 0)).any()
        changed += int(diff.sum())
    assert changed > 50


def test_full_randomization_reproduces_and_seeds_differ(tmp_path):
    one = synthesize("ring", tmp_path / "one", randomize="full", **RING)
    again = synthesize("ring", tmp_path / "again", randomize="full", **RING)
    assert _tree(one) == _tree(again)
    other = synthesize("ring", tmp_path / "other", randomize="full", **{**RING, "seed": 1})
    images = lambda root: {k: v for k, v in _tree(root).items() if k.startswith("Image_subsets")}
    assert all(images(one)[k] != v for k, v in images(other).items())


@pytest.mark.slow
def test_full_randomization_gives_the_same_bytes_in_worker_processes(tmp_path):
    one = synthesize("ring", tmp_path / "one", randomize="full", **RING)
    assert _tree(synthesize("ring", tmp_path / "two", randomize="full", **{**RING, "workers": 2})) == _tree(one)


def test_writer_records_the_switches_refuses_others_and_resumes(tmp_path):
    root = synthesize("ring", tmp_path / "ds", randomize="full", **RING)
    marker = yaml.safe_load((root / "synth.json").read_text())
    assert marker["randomize"] == dict.fromkeys(SWITCHES, True)
    with pytest.raises(DatasetError, match=r"randomize\.camera_jpeg: True -> False"):
        synthesize("ring", root, randomize={"preset": "full", "camera_jpeg": False}, **RING)
    with pytest.raises(DatasetError, match="different parameters"):
        synthesize("ring", root, **RING)
    before = _tree(root)
    (root / "annotations_positions" / "00000001.json").unlink()
    (root / "Image_subsets" / "C1" / "00000001.png").unlink()
    synthesize("ring", root, randomize=DomainRandomization.preset("full"), **RING)
    assert _tree(root) == before  # the missing frame redrawn with the same bytes
    synthesize("ring", root, overwrite=True, **RING)
    assert "randomize" not in yaml.safe_load((root / "synth.json").read_text())


@pytest.mark.parametrize(
    ("value", "message"),
    [("half", "unknown preset 'half'"), ({"bogus": True}, "unknown switch.*bogus"), ({"camera_jpeg": "yes"}, "camera_jpeg='yes'"), (3, "got 3")],
)
def test_bad_randomization_options_raise_one_line_config_errors(value, message):
    with pytest.raises(ConfigError, match=message):
        DomainRandomization.of(value)


def test_presets_and_overrides():
    assert not DomainRandomization.of(None).any and DomainRandomization.of("none") == DomainRandomization()
    full = DomainRandomization.of("full")
    assert all(full.to_dict().values())
    some = DomainRandomization.of({"preset": "full", "camera_jpeg": False})
    assert [k for k, v in some.to_dict().items() if not v] == ["camera_jpeg"]


def test_the_randomize_configs_name_every_switch_and_compose():
    for name, value in (("none", False), ("full", True)):
        node = yaml.safe_load((CONF / "randomize" / f"{name}.yaml").read_text())
        assert node.pop("_target_") == "pvhdet.simulator.DomainRandomization"
        assert node == dict.fromkeys(SWITCHES, value)
    cfg = compose_cfg(["data=synthetic_multiviewx_dr", "data.synth.randomize.people_patterns=false"])
    assert cfg.data.root.endswith("synthetic_multiviewx_dr")
    synth = hydra.utils.instantiate(cfg.data.synth)
    assert synth.rig == "multiviewx" and synth.randomize == DomainRandomization.of({"preset": "full", "people_patterns": False})
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        command = compose("synth", overrides=["randomize=full", "randomize.camera_jpeg=false"])
    assert hydra.utils.instantiate(command.randomize) == DomainRandomization.of({"preset": "full", "camera_jpeg": False})


@pytest.mark.parametrize("group", ["people", "scene", "light", "camera"])
def test_each_ablation_preset_turns_off_its_group_and_nothing_else(group):
    """``randomize/no_<group>``: the rows of the transfer ablation (README "Pixels it has never seen")."""
    cfg = compose_cfg(["experiment=transfer_multiviewx", f"randomize@data.synth.randomize=no_{group}"])
    off = [k for k, v in hydra.utils.instantiate(cfg.data.synth).randomize.to_dict().items() if not v]
    assert off and off == [s for s in SWITCHES if s.split("_")[0] == group]


def test_shadow_casters_on_a_hand_worked_tower():
    tower = box((1.0, 1.0), 0.0, (2.0, 2.0, 10.0), np.ones(3))  # x, y in [0, 2], z in [0, 10]
    sun = np.array([1.0, 0.0, 1.0]) / math.sqrt(2)  # 45 degrees high, towards +x
    casters = ShadowCasters.of([tower])
    # From (-3, 1, 0) the ray reaches x = 0 at z = 3 (inside the tower); from (-12, 1, 0) at z = 12 (above it).
    points = np.array([[-3.0, 1.0, 0.0], [-12.0, 1.0, 0.0], [3.0, 1.0, 0.0], [-3.0, 3.5, 0.0], [-9.0, 1.0, 0.5]])
    np.testing.assert_array_equal(casters.sunlit(points, sun), [False, True, True, True, False])
    assert casters.sunlit(points[:1], sun, exclude=0).all()


def test_people_out_of_the_sun_get_the_sky_light_only():
    scene = build_scene(RIG, 1, 0, num_people=3, texel=0.05, randomize=DomainRandomization(light_sun=True))
    body = pose_bodies(scene.people[0], scene.appearance)
    light = scene.lighting
    centres = np.einsum("ks,nsc->nkc", PART_MEMBERS, np.concatenate([body.centres, body.ring_centre], 1))  # N x NPART x 3
    base, high, _ = part_shading(body, RIG.cameras[0], light, centres, np.zeros(3))
    np.testing.assert_allclose(base, np.broadcast_to(light.ambient * light.sky_light, base.shape))
    np.testing.assert_allclose(high, np.broadcast_to(light.ambient * light.sky_light, high.shape))
    lit, _, _ = part_shading(body, RIG.cameras[0], light, centres, np.ones(3))
    assert (lit >= base).all() and (lit > base).any()


def test_stationary_people_stay_put_sit_on_seats_and_walkers_keep_clear():
    scene = build_scene(load_rig("multiviewx"), 12, 0, num_people=40, texel=0.05, randomize=DomainRandomization(people_postures=True))
    first = scene.people[0]
    sitting = first.sitting
    still = sitting | (first.gait == STANDING_GAIT)  # the walkers start at gait 0
    assert sitting.any() and (still & ~sitting).any()
    for p in scene.people:
        np.testing.assert_array_equal(p.xy[still], first.xy[still])
        gaps = np.linalg.norm(p.xy[~still][:, None] - first.xy[still][None], axis=-1)
        assert gaps.min() > STANDING_RADIUS  # walkers keep out of the standing and sitting people's footprints
        assert gaps[:, sitting[still]].min() > SITTING_RADIUS
    body = pose_bodies(first, scene.appearance)
    for n in np.flatnonzero(sitting):
        h, b = scene.appearance.height[body.rows[n]], scene.appearance.build[body.rows[n]]
        hip = SPHERE_INDEX["hip_L"]
        assert body.centres[n, hip, 2] - body.radii[n, hip] == pytest.approx(seat_height(h, b))  # on the seat
        assert body.centres[n, SPHERE_INDEX["ankle_L"], 2] == pytest.approx(ANKLE_HEIGHT * h)  # feet on the ground


def test_sensor_noise_has_the_drawn_standard_deviation():
    sensor = sample_sensor(0, 0, 1.0, (200, 300), DomainRandomization(camera_noise=True))
    grey = np.full((200, 300, 3), 100, np.uint8)
    out = sensor.develop(grey, np.ones(3), frame=0).astype(float)
    expected = math.sqrt(sensor.read_noise**2 + sensor.shot_noise * 100)
    assert np.std(out - 100) == pytest.approx(expected, rel=0.05)
    assert abs(np.mean(out) - 100) < 0.1
    assert not np.array_equal(out, sensor.develop(grey, np.ones(3), frame=1))  # fresh noise every frame


def test_lighting_switches_draw_their_own_streams():
    base, sun_only = sample_lighting(0), sample_lighting(0, DomainRandomization(light_sun=True))
    both = sample_lighting(0, DomainRandomization(light_sun=True, light_sky=True))
    np.testing.assert_array_equal(sun_only.sky_top, base.sky_top)  # light_sun leaves the sky
    np.testing.assert_array_equal(both.sun, sun_only.sun)  # light_sky leaves the sun
    assert not np.array_equal(sun_only.sun, base.sun) and not np.array_equal(both.sky_top, base.sky_top)
