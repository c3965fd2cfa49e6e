"""Unit tests of scripts/reproduce-tools on small HDF5 files laid out like `ogmsim generate`
output (run by CTest as `reproduce_tools_unit`, label unit; needs h5py and numpy, which
scripts/setup installs)."""
import json
import math
import os
import subprocess
import tempfile
import unittest

import h5py
import numpy as np

from test_results_scripts import ROOT, load_script

TOOL = os.path.join(ROOT, "scripts", "reproduce-tools")
T, N = 20, 8  # frames per window, grid side


def read_json(path):
    with open(path) as f:
        return json.load(f)


def straight(n_frames, speed=1.0, heading=0.0):
    return [[i * speed * math.cos(heading), i * speed * math.sin(heading), heading] for i in range(n_frames)]


def turning(n_frames, total_deg):
    rate = math.radians(total_deg) / (n_frames - 1)
    return [[i * 1.0, 0.0, math.atan2(math.sin(i * rate), math.cos(i * rate))] for i in range(n_frames)]


def write_dataset(path, poses, smgm_seed=0, dyn_cells=None, eogm_shift=0.0):
    """One file with train/val/test splits; the test split has the given ego poses."""
    rng = np.random.default_rng(smgm_seed)
    with h5py.File(path, "w") as f:
        for split in ("train", "val", "test"):
            n = len(poses) if split == "test" else 2
            g = f.create_group(split)
            pose = np.array(poses if split == "test" else [straight(T)] * n, dtype=np.float64)
            g["ego_pose"] = pose
            g["eogm"] = np.full((n, T, 2, N, N), 0.25 + eogm_shift, np.float32)
            g["smgm"] = rng.integers(0, 11, (n, T, N, N), dtype=np.uint8)
            mask = np.zeros((n, T, N, N), np.uint8)
            if split == "test":
                for i, cells in enumerate(dyn_cells or []):  # the first CELLS cells of each predicted frame
                    mask[i, 5:].reshape(T - 5, N * N)[:, :cells] = 1
            g["dynamic_mask"] = mask


class Pairs(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.d = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def run_pairs(self, a, b):
        out = os.path.join(self.d, "pairs.json")
        r = subprocess.run([TOOL, "pairs", a, b, out], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertFalse(os.path.exists(out + ".tmp"))
        return read_json(out)

    def test_files_differing_in_smgm_only_are_a_pair(self):
        a, b = os.path.join(self.d, "a.h5"), os.path.join(self.d, "b.h5")
        write_dataset(a, [straight(T)] * 3, smgm_seed=1)
        write_dataset(b, [straight(T)] * 3, smgm_seed=2)
        res = self.run_pairs(a, b)
        self.assertTrue(res["identical"])
        t = res["splits"]["test"]
        self.assertEqual(t["windows"], 3)
        self.assertEqual(t["smgm_cells"], 3 * T * N * N)
        # two independent uniform draws over 11 labels agree on ~1/11 of the cells
        self.assertGreater(t["smgm_cells_differing"], 0.8 * t["smgm_cells"])

    def test_an_eogm_difference_is_reported(self):
        a, b = os.path.join(self.d, "a.h5"), os.path.join(self.d, "b.h5")
        write_dataset(a, [straight(T)] * 3)
        write_dataset(b, [straight(T)] * 3, eogm_shift=1e-6)
        res = self.run_pairs(a, b)
        self.assertFalse(res["identical"])
        self.assertEqual(res["splits"]["train"]["differing"], ["eogm"])
        self.assertEqual(res["splits"]["test"]["smgm_cells_differing"], 0)

    def test_a_missing_file_is_one_line_and_exit_2(self):
        a = os.path.join(self.d, "a.h5")
        write_dataset(a, [straight(T)])
        r = subprocess.run([TOOL, "pairs", a, os.path.join(self.d, "none.h5"), os.path.join(self.d, "o.json")],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1)
        self.assertIn("none.h5", r.stderr)


class Picks(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.path = os.path.join(self.tmp.name, "d.h5")
        self.tool = load_script("reproduce-tools")

    def tearDown(self):
        self.tmp.cleanup()

    def test_names_the_sharpest_turn_and_the_busiest_straight_case(self):
        poses = [straight(T), turning(T, 30), straight(T, speed=0.0), turning(T, 60), straight(T, heading=1.0),
                 turning(T, 10)]
        # sample 2 is parked (busiest, but the ego does not move); 4 is the busiest moving straight case
        write_dataset(self.path, poses, dyn_cells=[8, 0, 60, 0, 40, 0])
        self.assertEqual(self.tool.manoeuvre_picks(self.path), [3, 4])
        r = subprocess.run([TOOL, "picks", self.path], capture_output=True, text=True)
        self.assertEqual(r.stdout, " --qualitative-samples 3,4\n")

    def test_a_heading_that_wraps_past_pi_is_a_small_turn(self):
        wrap = [[i * 1.0, 0.0, math.pi - 0.01 if i % 2 == 0 else -math.pi + 0.01] for i in range(T)]
        write_dataset(self.path, [wrap, turning(T, 30)], dyn_cells=[8, 0])
        # 0 is the straight case (not a 358 deg turn, which would outrank 1 as the turning one)
        self.assertEqual(self.tool.manoeuvre_picks(self.path), [0, 1])

    def test_the_limit_restricts_the_candidates(self):
        write_dataset(self.path, [straight(T), turning(T, 45)], dyn_cells=[8, 0])
        self.assertEqual(self.tool.manoeuvre_picks(self.path, 1), [0])

    def test_no_moving_sample_names_nothing(self):
        write_dataset(self.path, [straight(T, speed=0.0)], dyn_cells=[8])
        r = subprocess.run([TOOL, "picks", self.path], capture_output=True, text=True)
        self.assertEqual((r.returncode, r.stdout), (0, ""))


class SmgmProbe(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.src = os.path.join(self.tmp.name, "noisy.h5")
        write_dataset(self.src, [straight(T)] * 5, smgm_seed=3)

    def tearDown(self):
        self.tmp.cleanup()

    def probe(self, mode):
        out = os.path.join(self.tmp.name, f"probe-{mode}.h5")
        r = subprocess.run([TOOL, "smgm-probe", self.src, out, mode], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertFalse(os.path.exists(out + ".tmp"))
        return out

    def test_zeroed_changes_the_test_smgms_only(self):
        out = self.probe("zeroed")
        with h5py.File(self.src, "r") as s, h5py.File(out, "r") as p:
            self.assertFalse(np.any(p["test/smgm"][:]))
            np.testing.assert_array_equal(p["train/smgm"][:], s["train/smgm"][:])
            np.testing.assert_array_equal(p["test/eogm"][:], s["test/eogm"][:])
            self.assertIn("zeroed", p.attrs["smgm_probe"])

    def test_shuffled_is_a_derangement_of_the_test_windows(self):
        out = self.probe("shuffled")
        with h5py.File(self.src, "r") as s, h5py.File(out, "r") as p:
            src, got = s["test/smgm"][:], p["test/smgm"][:]
            for i in range(5):
                np.testing.assert_array_equal(got[i], src[(i + 2) % 5])
                self.assertFalse(np.array_equal(got[i], src[i]))

    def test_an_unknown_mode_leaves_nothing(self):
        out = os.path.join(self.tmp.name, "probe.h5")
        r = subprocess.run([TOOL, "smgm-probe", self.src, out, "reversed"], capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertIn("reversed", r.stderr)
        self.assertEqual(sorted(os.listdir(self.tmp.name)), ["noisy.h5"])


class SmgmQuality(unittest.TestCase):
    def test_cell_accuracy_and_iou_against_the_true_labels(self):
        with tempfile.TemporaryDirectory() as d:
            t, n, out = (os.path.join(d, x) for x in ("true.h5", "noisy.h5", "q.json"))
            write_dataset(t, [straight(T)] * 2, smgm_seed=1)
            write_dataset(n, [straight(T)] * 2, smgm_seed=1)
            with h5py.File(t, "r+") as ft, h5py.File(n, "r+") as fn:
                for split in ("train", "val", "test"):
                    sm = np.full(ft[split]["smgm"].shape, 8, np.uint8)  # road everywhere ...
                    sm[..., 0, :] = 0  # ... but an unobserved first row
                    sm[..., 1, :2] = 1  # and two car cells per row 1
                    ft[split]["smgm"][...] = sm
                    noisy = sm.copy()
                    noisy[..., 1, 0] = 4  # one car cell reported pedestrian
                    noisy[..., 0, 0] = 4  # an unobserved cell: not scored
                    fn[split]["smgm"][...] = noisy
            subprocess.run([TOOL, "smgm-quality", t, n, out], check=True, capture_output=True)
            q = read_json(out)
            frames = 6 * T  # 2 + 2 + 2 windows of T frames
            self.assertEqual(q["observed_cells"], frames * (N - 1) * N)
            self.assertAlmostEqual(q["accuracy"], 1 - 1 / ((N - 1) * N))
            self.assertAlmostEqual(q["classes"]["car"]["iou"], 0.5)
            self.assertAlmostEqual(q["classes"]["pedestrian"]["iou"], 0.0)
            self.assertAlmostEqual(q["classes"]["road"]["iou"], 1.0)
            self.assertAlmostEqual(q["classes"]["car"]["true_share"], 2 / ((N - 1) * N))
            # the mean over the classes in the truth (car, road): pedestrian's false alarm
            # costs car an FN, and is not a class of its own
            self.assertAlmostEqual(q["miou_present"], 0.75)

    def test_files_of_different_runs_are_refused(self):
        with tempfile.TemporaryDirectory() as d:
            t, n = os.path.join(d, "t.h5"), os.path.join(d, "n.h5")
            write_dataset(t, [straight(T)])
            write_dataset(n, [straight(T)], eogm_shift=0.1)
            r = subprocess.run([TOOL, "smgm-quality", t, n, os.path.join(d, "q.json")], capture_output=True,
                               text=True)
            self.assertEqual(r.returncode, 2)
            self.assertIn("eOGMs", r.stderr)
            self.assertFalse(os.path.exists(os.path.join(d, "q.json")))


class HeaderHash(unittest.TestCase):
    def test_reads_the_training_data_hash_of_a_checkpoint_header(self):
        with tempfile.TemporaryDirectory() as d:
            ck, out = os.path.join(d, "m.h5"), os.path.join(d, "h.json")
            with h5py.File(ck, "w") as f:
                f.attrs["header"] = json.dumps({"train_data_hash": "abc123", "model_type": "prednet"})
            subprocess.run([TOOL, "header-hash", ck, "runs/x.h5", out], check=True)
            self.assertEqual(read_json(out), {"content_hash": "abc123", "file": "runs/x.h5"})
            with h5py.File(ck, "w") as f:
                f.attrs["other"] = "x"
            r = subprocess.run([TOOL, "header-hash", ck, "runs/x.h5", out], capture_output=True, text=True)
            self.assertEqual(r.returncode, 2)
            self.assertIn("header", r.stderr)


class Lanes(unittest.TestCase):
    """scripts/reproduce-lanes' arguments: only a bad one is tried, so no lane starts."""

    def lanes(self, *args):
        with tempfile.TemporaryDirectory() as d:
            env = dict(os.environ, OGM_RUN=os.path.join(d, "run"))
            r = subprocess.run([os.path.join(ROOT, "scripts", "reproduce-lanes"), *args],
                               capture_output=True, text=True, env=env)
            self.assertFalse(os.path.exists(os.path.join(d, "run", "logs", "lane-a.pid")))
            if r.returncode == 2:  # refused before anything was made
                self.assertFalse(os.path.exists(os.path.join(d, "run")))
            return r

    def test_help_prints_the_usage_and_starts_nothing(self):
        r = self.lanes("--help")
        self.assertEqual(r.returncode, 0)
        self.assertIn("--lane a|b STEP", r.stdout)

    def test_an_unknown_argument_is_one_line_and_exit_2(self):
        for args in (["--bogus"], ["--lane", "c", "evaluate"], ["--lane", "a"], ["--restore", "x"]):
            r = self.lanes(*args)
            self.assertEqual(r.returncode, 2, args)
            self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
            self.assertIn(args[-1], r.stderr)  # names the value it refused


class Reproduce(unittest.TestCase):
    def test_help_prints_the_header_and_makes_nothing(self):
        with tempfile.TemporaryDirectory() as d:
            env = dict(os.environ, OGM_RUN=os.path.join(d, "run"), OGMSIM=os.path.join(d, "no-binary"))
            r = subprocess.run([os.path.join(ROOT, "scripts", "reproduce"), "--help"], capture_output=True,
                               text=True, env=env)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertIn("scripts/reproduce --estimate", r.stdout)
            self.assertIn("OGM_INTERIM_FORCE", r.stdout)  # the whole header, not its first lines
            self.assertNotIn("set -euo", r.stdout)
            self.assertFalse(os.path.exists(os.path.join(d, "run")))  # before mkdir and the binary check


if __name__ == "__main__":
    unittest.main()
