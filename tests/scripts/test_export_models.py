"""scripts/export-models on a run folder restored from the shipped checkpoints (a lost
machine, scripts/reproduce-lanes): the shipped rows stay as they are, nothing is retrained.
Needs the ogmsim binary (OGMSIM, set by CTest), which re-evaluates the rows on the committed
verification file."""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "export-models")
BEGIN = "<!-- verify-models:begin"


def block(path):
    text = open(path, encoding="utf-8").read()
    body = text[text.index("\n", text.index(BEGIN)) + 1: text.index("<!-- verify-models:end")]
    return json.loads(body.strip().removeprefix("```json").removesuffix("```"))


class ExportRestored(unittest.TestCase):
    def test_a_restored_shipped_checkpoint_keeps_its_row(self):
        shipped = block(os.path.join(ROOT, "docs", "MODELS.md"))["models"]
        with tempfile.TemporaryDirectory() as tmp:
            models = os.path.join(tmp, "run", "models")
            os.makedirs(models)
            for name in shipped:
                shutil.copyfile(os.path.join(ROOT, shipped[name]["file"]), os.path.join(models, name + ".h5"))
                open(os.path.join(models, name + ".done"), "w").close()
                with open(os.path.join(models, name + ".meta.json"), "w") as f:
                    # a data file that does not exist: retraining or re-exporting would fail
                    json.dump({"model": name, "data": "runs/lost/data.h5", "config": "predictor/configs/cpu.yaml"}, f)
            doc = os.path.join(tmp, "MODELS.md")
            shutil.copyfile(os.path.join(ROOT, "docs", "MODELS.md"), doc)
            r = subprocess.run([sys.executable, SCRIPT, "--run", os.path.join(tmp, "run"), "--models",
                                ",".join(shipped), "--doc", doc, "--assets", os.path.join(tmp, "assets")],
                               capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            got = block(doc)["models"]
            self.assertEqual(sorted(got), sorted(shipped))
            for name, m in shipped.items():
                self.assertEqual(got[name]["row"], m["row"])
                self.assertEqual(got[name]["sha256"], m["sha256"])
                for k in ("mse", "is", "dynamic_mse"):
                    self.assertAlmostEqual(got[name][k], m[k], delta=1e-4)
            self.assertFalse(os.listdir(os.path.join(tmp, "assets")))  # nothing re-exported


    def test_a_finished_run_without_its_resume_state_is_refused_before_anything_is_written(self):
        # `train --resume --export` with no CKPT.last.h5 would train the model from the start
        with tempfile.TemporaryDirectory() as tmp:
            models, assets = os.path.join(tmp, "run", "models"), os.path.join(tmp, "assets")
            os.makedirs(models)
            os.makedirs(assets)
            for name in ("ours", "prednet"):
                shutil.copyfile(os.path.join(ROOT, "assets", "models", "prednet.h5"), os.path.join(models, name + ".h5"))
                open(os.path.join(models, name + ".done"), "w").close()
                with open(os.path.join(models, name + ".meta.json"), "w") as f:
                    json.dump({"model": "prednet", "data": "runs/lost/data.h5", "config": "predictor/configs/cpu.yaml"}, f)
            open(os.path.join(models, "ours.last.h5"), "w").close()  # ours has it, prednet not
            doc = os.path.join(tmp, "MODELS.md")
            with open(doc, "w") as f:
                f.write("# no export yet\n")
            r = subprocess.run([sys.executable, SCRIPT, "--run", os.path.join(tmp, "run"), "--models", "ours,prednet",
                                "--doc", doc, "--assets", assets], capture_output=True, text=True)
            self.assertEqual(r.returncode, 2)
            self.assertIn("prednet.last.h5 is missing", r.stderr)
            self.assertEqual(os.listdir(assets), [])
            with open(doc) as f:
                self.assertEqual(f.read(), "# no export yet\n")

    def test_an_interim_export_lands_in_the_assets_folder_with_its_figures(self):
        # the staged copy is evaluated, then moved into --assets (here outside the repository)
        shipped = block(os.path.join(ROOT, "docs", "MODELS.md"))["models"]["prednet"]
        with tempfile.TemporaryDirectory() as tmp:
            models, assets = os.path.join(tmp, "run", "models"), os.path.join(tmp, "assets")
            os.makedirs(models)
            shutil.copyfile(os.path.join(ROOT, shipped["file"]), os.path.join(models, "prednet.h5"))
            with open(os.path.join(models, "prednet.log.json"), "w") as f:
                json.dump({"epochs": []}, f)
            with open(os.path.join(models, "prednet.meta.json"), "w") as f:
                json.dump({"model": "prednet", "data": "runs/lost/data.h5", "config": "predictor/configs/cpu.yaml"}, f)
            doc = os.path.join(tmp, "MODELS.md")
            r = subprocess.run([sys.executable, SCRIPT, "--run", os.path.join(tmp, "run"), "--models", "prednet",
                                "--interim", "--doc", doc, "--assets", assets], capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertEqual(sorted(os.listdir(assets)), ["prednet.h5", "prednet.log.json"])
            got = block(doc)["models"]["prednet"]
            self.assertEqual(got["sha256"], shipped["sha256"])
            self.assertEqual(os.path.normpath(os.path.join(ROOT, got["file"])), os.path.join(assets, "prednet.h5"))
            self.assertTrue(got["row"]["state"].startswith("INTERIM"))
            for k in ("mse", "is", "dynamic_mse"):
                self.assertAlmostEqual(got[k], shipped[k], delta=1e-4)

    def test_a_damaged_verify_block_is_an_error_not_an_empty_export(self):
        with tempfile.TemporaryDirectory() as tmp:
            doc = os.path.join(tmp, "MODELS.md")
            with open(doc, "w") as f:
                f.write(BEGIN + " (scripts/verify-models reads this block) -->\n```json\n{\"models\": <<<<<<< HEAD\n```\n<!-- verify-models:end -->\n")
            r = subprocess.run([sys.executable, SCRIPT, "--run", os.path.join(tmp, "run"), "--doc", doc,
                                "--assets", os.path.join(tmp, "assets")], capture_output=True, text=True)
            self.assertEqual(r.returncode, 2)
            self.assertIn("verify-models block is not readable", r.stderr)

if __name__ == "__main__":
    unittest.main()
