"""scripts/run-state: the run folder's durable subset saved into, and restored from, a state
folder (standard library only)."""
import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.path.dirname(__file__), "..", "..", "scripts", "run-state")


def write(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data)


def tree(root):
    out = {}
    for d, _, files in os.walk(root):
        for fn in files:
            p = os.path.join(d, fn)
            with open(p, "rb") as f:
                out[os.path.relpath(p, root)] = f.read()
    return out


class RunStateTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.run_dir = os.path.join(self.tmp.name, "run")
        self.state = os.path.join(self.tmp.name, "state")
        kept = {
            "grid-noise.yaml": b"smgm: {}\n", "noise.json": b"{}", "steps.jsonl": b"{}\n",
            "data/noisy.meta.json": b"{}", "data/noisy.stats.json": b"{}",
            "models/ours.last.h5": b"\x89HDF resume", "models/ours.h5": b"\x89HDF best",
            "models/ours.log.json": b"{}", "models/prednet.done": b"",
            "eval/test.meta.json": b"{}", "eval/test/metrics.json": b"{\"models\": {}}",
            "calib/pair/noisy.quality.json": b"{}",
            # the seed study: its records are kept, its checkpoints are not
            "models/seed-ours-s2.log.json": b"{}", "models/seed-ours-s2.done": b"",
        }
        dropped = {
            "models/seed-ours-s2.h5": b"\x89HDF best", "models/seed-ours-s2.last.h5": b"\x89HDF resume",
            "data/noisy.h5": b"dataset", "eval/test/curve_mse.png": b"png", "logs/train-ours.log": b"log",
            "models/.ours.last.h5.tmp-12-3": b"half", "eval/test/sub/metrics.json": b"{}", "hash/noisy.h5": b"x",
            # measurements of the dataset file: remade with it, never restored
            "data/noisy.hash.json": b"{}", "data/noisy.pairs.json": b"{}",
        }
        for rel, data in {**kept, **dropped}.items():
            write(os.path.join(self.run_dir, rel), data)
        self.kept = {os.path.normpath(k): v for k, v in kept.items()}

    def tearDown(self):
        self.tmp.cleanup()

    def call(self, *args):
        return subprocess.run([sys.executable, SCRIPT, *args, "--run", self.run_dir, "--state", self.state],
                              capture_output=True, text=True)

    def test_save_keeps_the_durable_subset_and_restore_brings_it_back(self):
        self.assertEqual(self.call("save").returncode, 0)
        saved = tree(self.state)
        saved.pop("MANIFEST.json")
        self.assertEqual(saved, self.kept)
        fresh = os.path.join(self.tmp.name, "fresh")
        r = subprocess.run([sys.executable, SCRIPT, "restore", "--run", fresh, "--state", self.state],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(tree(fresh), self.kept)

    def test_restore_never_overwrites_what_the_run_folder_has(self):
        self.call("save")
        write(os.path.join(self.run_dir, "models", "ours.last.h5"), b"newer")
        os.remove(os.path.join(self.run_dir, "models", "ours.h5"))
        self.assertEqual(self.call("restore").returncode, 0)
        got = tree(self.run_dir)
        self.assertEqual(got[os.path.join("models", "ours.last.h5")], b"newer")
        self.assertEqual(got[os.path.join("models", "ours.h5")], b"\x89HDF best")

    def test_save_drops_what_the_run_folder_no_longer_holds_only_with_prune(self):
        self.call("save")
        os.remove(os.path.join(self.run_dir, "models", "ours.last.h5"))
        # a run folder that has not restored (a new machine) must not empty the state
        r = self.call("save")
        self.assertEqual(r.returncode, 2)
        self.assertIn("models/ours.last.h5", r.stderr)
        self.assertIn(os.path.join("models", "ours.last.h5"), tree(self.state))
        self.assertEqual(self.call("save", "--prune").returncode, 0)
        self.assertNotIn(os.path.join("models", "ours.last.h5"), tree(self.state))

    def test_a_run_folder_behind_the_state_is_not_saved_without_force(self):
        # a run restarted from nothing before a restore: the restore keeps its files, so a
        # save would replace the state's longer training with the new, shorter one
        write(os.path.join(self.run_dir, "models", "ours.log.json"), b'{"epochs": [{}, {}, {}]}')
        write(os.path.join(self.run_dir, "steps.jsonl"), b'{"name": "data"}\n{"name": "train"}\n')
        self.assertEqual(self.call("save").returncode, 0)
        write(os.path.join(self.run_dir, "steps.jsonl"), b'{"name": "data"}\n{"name": "train"}\n{"name": "x"}\n')
        write(os.path.join(self.run_dir, "models", "ours.log.json"), b'{"epochs": [{}, {}, {}, {}]}')
        self.assertEqual(self.call("save").returncode, 0)  # ahead of the state: saved
        write(os.path.join(self.run_dir, "models", "ours.log.json"), b'{"epochs": [{}]}')
        r = self.call("save")
        self.assertEqual(r.returncode, 2)
        self.assertIn("models/ours.log.json has 1 epoch(s), the state's copy 4", r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1)
        write(os.path.join(self.run_dir, "models", "ours.log.json"), b'{"epochs": [{}, {}, {}, {}, {}]}')
        write(os.path.join(self.run_dir, "steps.jsonl"), b'{"name": "train"}\n')
        r = self.call("save")
        self.assertEqual(r.returncode, 2)
        self.assertIn("steps.jsonl does not continue the state's record", r.stderr)
        self.assertEqual(tree(self.state)["steps.jsonl"], b'{"name": "data"}\n{"name": "train"}\n{"name": "x"}\n')
        self.assertEqual(self.call("save", "--force").returncode, 0)
        self.assertEqual(tree(self.state)["steps.jsonl"], b'{"name": "train"}\n')

    def test_reproduce_restores_a_new_run_folder_before_any_step(self):
        self.assertEqual(self.call("save").returncode, 0)
        reproduce = os.path.join(os.path.dirname(SCRIPT), "reproduce")
        fresh = os.path.join(self.tmp.name, "fresh")
        env = dict(os.environ, OGMSIM="/bin/true", OGM_RUN=fresh, OGM_RUN_STATE=self.state)
        r = subprocess.run(["bash", reproduce, "--list"], env=env, capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        got = tree(fresh)
        self.assertEqual({k: got[k] for k in self.kept}, self.kept)
        # a run folder with steps recorded is the run itself: nothing is restored into it
        os.remove(os.path.join(fresh, "models", "ours.h5"))
        subprocess.run(["bash", reproduce, "--list"], env=env, capture_output=True, text=True)
        self.assertNotIn(os.path.join("models", "ours.h5"), tree(fresh))

    def test_the_manifest_hashes_what_was_copied(self):
        self.call("save")
        write(os.path.join(self.run_dir, "models", "ours.log.json"), b"{\"epochs\": [1]}")
        self.assertEqual(self.call("save").returncode, 0)
        fresh = os.path.join(self.tmp.name, "fresh")
        r = subprocess.run([sys.executable, SCRIPT, "restore", "--run", fresh, "--state", self.state],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(tree(fresh)[os.path.join("models", "ours.log.json")], b"{\"epochs\": [1]}")

    def test_a_damaged_state_file_is_one_line_and_exit_2(self):
        self.call("save")
        write(os.path.join(self.state, "models", "ours.h5"), b"damaged")
        fresh = os.path.join(self.tmp.name, "fresh")
        r = subprocess.run([sys.executable, SCRIPT, "restore", "--run", fresh, "--state", self.state],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1)
        self.assertIn("models/ours.h5", r.stderr)
        self.assertIn("SHA-256", r.stderr)

    def test_a_save_that_would_change_too_much_is_refused_before_copying(self):
        self.assertEqual(self.call("save").returncode, 0)
        before = tree(self.state)
        # 2 MB of new checkpoint: over a 1 MB budget, so nothing is copied
        write(os.path.join(self.run_dir, "models", "ours.last.h5"), b"\x89HDF" + b"x" * 2_000_000)
        r = self.call("save", "--dry-run")  # lists the change, copies nothing
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("models/ours.last.h5", r.stdout)
        self.assertIn("would change 1 files", r.stdout)
        self.assertEqual(tree(self.state), before)
        r = self.call("save", "--max-mb", "1")
        self.assertEqual(r.returncode, 2)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1)
        self.assertIn("models/ours.last.h5", r.stderr)
        self.assertIn("--max-mb", r.stderr)
        self.assertEqual(tree(self.state), before)
        # only what changed counts: the unchanged files fit any budget, the change fits 3 MB
        r = self.call("save", "--max-mb", "3")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("1 new or changed", r.stdout)
        self.assertEqual(self.call("save", "--max-mb", "0.001").returncode, 0)
        self.assertEqual(self.call("save", "--max-mb", "0").returncode, 2)

    def test_a_finished_runs_resume_state_is_kept_only_for_shipped_models(self):
        for rel in ("models/ours-x.h5", "models/ours-x.last.h5", "models/ours-x.semantic.last.h5",
                    "models/prednet.last.h5", "models/ours-y.last.h5"):
            write(os.path.join(self.run_dir, rel), b"\x89HDF " + rel.encode())
        write(os.path.join(self.run_dir, "models", "ours-x.done"), b"")
        # ours-y is still training: its resume state goes into the state
        self.assertEqual(self.call("save").returncode, 0)
        saved = tree(self.state)
        self.assertIn(os.path.join("models", "ours-x.h5"), saved)
        self.assertNotIn(os.path.join("models", "ours-x.last.h5"), saved)
        self.assertNotIn(os.path.join("models", "ours-x.semantic.last.h5"), saved)
        self.assertIn(os.path.join("models", "prednet.last.h5"), saved)  # shipped: export-models needs it
        self.assertIn(os.path.join("models", "ours-y.last.h5"), saved)
        # ours-y finishes: the resume state the state already holds stays as it was saved (neither
        # a deletion nor an update to submit), and a restore still checks it against the manifest
        write(os.path.join(self.run_dir, "models", "ours-y.last.h5"), b"\x89HDF final epoch")
        write(os.path.join(self.run_dir, "models", "ours-y.done"), b"")
        r = self.call("save")
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("1 new or changed", r.stdout)  # ours-y.done
        self.assertEqual(tree(self.state)[os.path.join("models", "ours-y.last.h5")], b"\x89HDF models/ours-y.last.h5")
        fresh = os.path.join(self.tmp.name, "fresh")
        r = subprocess.run([sys.executable, SCRIPT, "restore", "--run", fresh, "--state", self.state],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)


if __name__ == "__main__":
    unittest.main()
