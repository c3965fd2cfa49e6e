"""Unit tests of scripts/results-tables, scripts/collect-results and scripts/verify-models
(run by CTest as `results_scripts_unit`, label unit)."""
import contextlib
import importlib.machinery
import importlib.util
import json
import os
import subprocess
import sys
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def load_script(name):
    path = os.path.join(ROOT, "scripts", name)
    loader = importlib.machinery.SourceFileLoader(name.replace("-", "_"), path)
    spec = importlib.util.spec_from_loader(loader.name, loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    return mod


@contextlib.contextmanager
def collect_env(cr, figures, record):
    """collect-results with its figures folder and committed record moved into a test folder."""
    saved = cr.FIGURES, cr.RECORD, sys.argv
    cr.FIGURES, cr.RECORD = figures, record
    try:
        yield
    finally:
        cr.FIGURES, cr.RECORD, sys.argv = saved


def scratch_figures(tmp, sub):
    """An empty run folder tmp/run and one published figure tmp/docs-results/SUB/mse.png:
    (run, figures folder, the figure)."""
    run, figs = os.path.join(tmp, "run"), os.path.join(tmp, "docs-results")
    os.makedirs(run)
    os.makedirs(os.path.join(figs, sub))
    png = os.path.join(figs, sub, "mse.png")
    open(png, "w").close()
    return run, figs, png


def stat(mean, se, cw=None, steps=15):
    d = {"mean": mean, "stderr": se, "per_step": [mean * (i + 1) / 8 for i in range(steps)],
         "per_step_stderr": [se] * steps}
    if cw is not None:
        d["cellwise_stderr"] = cw
    return d


def model(mse, is_, dyn, persist_held=None):
    op = {}
    if persist_held is not None:
        op["car"] = {"seen": [10] * 15, "held": [persist_held] * 15, "rate": [persist_held / 10] * 15,
                     "rate_stderr": [0.1] * 15, "total": {"seen": 150, "held": 15 * persist_held}}
    return {"kind": "model", "latency_ms": 12.5, "mse": stat(mse, 1e-4, 2e-6), "is": stat(is_, 0.05),
            "dynamic_mse": stat(dyn, 1e-5, 3e-7), "object_persistence": op}


def fixture():
    rt = load_script("collect-results")
    return {
        "status": {"state": "in progress", "as_of": "fixed", "notes": ["a note"]},
        "paper": rt.PAPER,
        "noise": {"target_miou": 0.595, "achieved_miou": 0.5951, "clean_miou": 0.9, "flip_probability": 0.3,
                  "boundary_probability": 0.5, "boundary_radius": 0.5, "frames": 10, "points": 1000},
        "datasets": [], "training": [], "ablations": [{"model": "ours", "evaluation": "test"}],
        "evaluations": [{"name": "test", "title": "Test", "label": "", "data": "d.h5", "split": "test",
                         "samples": 4, "step_seconds": [0.1 * (i + 1) for i in range(15)],
                         "model_order": ["ours", "prednet", "persistence"],
                         "models": {"ours": model(0.02, 5.0, 0.0016, 8), "prednet": model(0.025, 6.0, 0.002, 2),
                                    "persistence": dict(model(0.04, 8.0, 0.004, 1), kind="baseline")}}],
        "compute": {"steps": [], "total_estimate_s": 7200, "total_basis": "x"},
    }


class ResultsTables(unittest.TestCase):
    def setUp(self):
        self.rt = load_script("results-tables")

    def test_reduction_formula_is_relative_to_the_baseline(self):
        self.assertAlmostEqual(self.rt.reduction(3.59, 2.87), 100 * (3.59 - 2.87) / 3.59)
        self.assertAlmostEqual(self.rt.reduction(3.59, 2.87), 20.06, places=2)  # the paper's 20.1 %
        self.assertIsNone(self.rt.reduction(0.0, 1.0))

    def test_table_scales_and_cellwise_stderr(self):
        t = self.rt.block_table(fixture(), "test")
        # MSE 0.02 -> 2.000 x10^-2, stderr 1e-4 -> 0.010, cell-wise 2e-6 -> 0.0002
        self.assertIn("| 2.000 ± 0.010 [0.0002] | 5.00 ± 0.05 | 1.600 ± 0.010 [0.0003] |", t)
        self.assertIn("2.87 ± 0.0010", t)  # the paper's figure beside ours
        self.assertIn("3.59 ± 0.0011", t)

    def test_reductions(self):
        r = self.rt.block_reductions(fixture(), "test")
        self.assertIn("| 2.500 | 2.000 | 20.0 % | 20.1 % |", r)  # MSE vs PredNet, paper's 20.1 %
        self.assertIn("| 6.000 | 5.000 | 16.7 % |", r)

    def test_persistence_at_half_second_steps(self):
        p = self.rt.block_persistence(fixture(), "test")
        self.assertIn("0.5 s", p)
        self.assertIn("1.5 s", p)
        self.assertIn("8/10 (0.80 ± 0.10)", p)
        # a different count at every step: 0.5 / 1.0 / 1.5 s are steps 5 / 10 / 15 (indices 4 / 9 / 14)
        doc = fixture()
        car = doc["evaluations"][0]["models"]["ours"]["object_persistence"]["car"]
        car["seen"] = [20 + i for i in range(15)]
        car["held"] = [i for i in range(15)]
        car["rate"] = [h / s for h, s in zip(car["held"], car["seen"])]
        row = next(line for line in self.rt.block_persistence(doc, "test").splitlines()
                   if line.startswith("| " + self.rt.name("ours") + " | car"))
        self.assertIn("| 4/24 (", row)
        self.assertIn("| 9/29 (", row)
        self.assertIn("| 14/34 (", row)

    def test_semantic_forecast_against_semantic_persistence(self):
        doc = fixture()
        self.assertIn("no semantic forecast", self.rt.block_semantic(doc, "test"))
        names = ["unobserved", "car", "other_vehicle", "bicyclist", "pedestrian", "traffic_object", "building",
                 "vegetation", "road", "undrivable", "ego", "others"]

        def scores(base):
            return {"accuracy": [base + 0.01 * i for i in range(15)], "miou": [base / 2] * 15,
                    "accuracy_all": base, "miou_all": base / 2,
                    "iou_all": {c: (None if c == "ego" else base / 3) for c in names[1:]}}
        doc["evaluations"][0]["models"]["ours"]["semantic_forecast"] = {
            "variant": "full", "class_names": names, "samples": 4, "model": scores(0.9), "persistence": scores(0.6)}
        t = self.rt.block_semantic(doc, "test").splitlines()
        self.assertIn("IoU pedestrian", t[2])
        self.assertNotIn("IoU road", t[2])  # only the moving classes
        module = next(line for line in t if "semantic module" in line)
        held = next(line for line in t if "last observed SMGM held" in line)
        # accuracy at 0.5 s is step index 4: 0.9 + 0.04 -> 94.0 %; 1.5 s index 14 -> 104.0
        self.assertTrue(module.startswith("| " + self.rt.name("ours") + " | full | semantic module | 94.0 | 99.0 |"))
        self.assertIn("| 45.0 | 45.0 | 45.0 | 90.0 | 45.0 | 30.0 |", module)
        self.assertIn("| 64.0 | 69.0 | 74.0 |", held)
        self.assertFalse(any("observed classes only" in line for line in t))  # a build without them
        sf = doc["evaluations"][0]["models"]["ours"]["semantic_forecast"]
        sf["model_observed"], sf["persistence_latest"] = scores(0.8), scores(0.7)
        t = self.rt.block_semantic(doc, "test").splitlines()
        self.assertEqual(len(t), 8)  # title, blank, header, rule, four forecasts
        obs = next(line for line in t if "semantic module, observed classes only" in line)
        latest = next(line for line in t if "latest observation of each cell held" in line)
        self.assertIn("| 84.0 | 89.0 | 94.0 |", obs)
        self.assertIn("| 74.0 | 79.0 | 84.0 |", latest)

    def test_semantic_iou_columns_cover_every_label_set_of_the_table(self):
        doc = fixture()
        full = ["unobserved", "car", "other_vehicle", "bicyclist", "pedestrian", "road"]
        four = ["unobserved", "vehicle", "cyclist", "pedestrian"]

        def forecast(variant, names, iou):
            s = {"accuracy": [0.5] * 15, "miou": [0.2] * 15, "accuracy_all": 0.5, "miou_all": 0.2,
                 "iou_all": {c: iou for c in names[1:]}}
            return {"variant": variant, "class_names": names, "samples": 4, "model": s}
        m = doc["evaluations"][0]["models"]
        m["ours"]["semantic_forecast"] = forecast("4-label", four, 0.3)
        m["prednet"]["semantic_forecast"] = forecast("full", full, 0.1)  # a second label set
        t = self.rt.block_semantic(doc, "test").splitlines()
        header = [c.strip() for c in t[2].split("|")]
        iou = [c for c in header if c.startswith("IoU")]
        self.assertEqual(iou, ["IoU car", "IoU other_vehicle", "IoU vehicle", "IoU bicyclist", "IoU cyclist",
                               "IoU pedestrian"])
        four_row = next(line for line in t if line.startswith("| " + self.rt.name("ours") + " |"))
        full_row = next(line for line in t if line.startswith("| " + self.rt.name("prednet") + " |"))
        # each label set fills its own columns; the other set's are "–"
        self.assertTrue(four_row.endswith("| – | – | 30.0 | – | 30.0 | 30.0 |"), four_row)
        self.assertTrue(full_row.endswith("| 10.0 | 10.0 | – | 10.0 | – | 10.0 |"), full_row)

    def test_class_weights_table_and_a_run_without_them(self):
        doc = fixture()
        self.assertIn("has no class weights", self.rt.block_class_weights(doc, "ours-b.semantic"))
        names = ["unobserved", "car", "pedestrian"]
        doc["evaluations"][0]["models"]["ours"]["semantic_forecast"] = {"variant": "full", "class_names": names}
        doc["training"] = [{"name": "ours-b.semantic", "class_weights": {
            "method": "median_frequency", "cells": [750, 200, 50], "weights": [0.2667, 1.0, 4.0]}}]
        t = self.rt.block_class_weights(doc, "ours-b.semantic")
        self.assertIn("the 1,000 cells", t)
        self.assertIn("| unobserved | 750 | 75.000 | 0.267 |", t)
        self.assertIn("| pedestrian | 50 | 5.000 | 4.000 |", t)

    def test_training_table_names_runs_on_a_subset_of_the_split(self):
        doc = fixture()
        doc["training"] = [{"name": "full-run", "train_sequences": {"used": 10, "of": 10}},
                           {"name": "dyn-run", "train_sequences": {"used": 563, "of": 1000}},
                           {"name": "old-run"}]
        t = self.rt.block_training(doc, "")
        self.assertIn("`dyn-run` on 563 of 1,000 training sequences (56.3 %)", t)
        self.assertNotIn("`full-run` on", t)
        doc["training"] = doc["training"][:1]
        self.assertNotIn("subset", self.rt.block_training(doc, ""))

    def test_is_missing_rows_and_builds_without_the_counts(self):
        doc = fixture()
        self.assertIn("has no missing-class counts", self.rt.block_is_missing(doc, "test"))
        self.assertIn("not run yet", self.rt.block_is_missing(doc, "nope"))
        doc["evaluations"][0]["models"]["prednet"]["is_missing_in_pred"] = {"occupied": 0.31, "unknown": 0.0,
                                                                            "free": 0.025}
        t = self.rt.block_is_missing(doc, "test")
        self.assertIn("| " + self.rt.name("prednet") + " | 31.0 | 0.0 | 2.5 | 6.00 ± 0.05 |", t)
        self.assertNotIn(self.rt.name("ours"), t)  # evaluated without the counts: no row
        kept = load_script("collect-results").trim_model(doc["evaluations"][0]["models"]["prednet"])
        self.assertEqual(kept["is_missing_in_pred"]["occupied"], 0.31)


    def test_seed_study_rows_and_the_seed_1_references(self):
        doc = fixture()
        self.assertIn("has not run yet", self.rt.block_seeds(doc, ""))

        def run(name, losses):
            return {"name": name, "state": "finished",
                    "val_curve": [{"passes": 125 * (i + 1), "stage": 1, "val_loss": v} for i, v in enumerate(losses)]}
        doc["training"] = [run("seed-ours-s2", [0.146, 0.1457]), run("seed-prednet-s2", [0.108, 0.064]),
                           run("ours-quarter", [0.137, 0.091, 0.060])]
        t = self.rt.block_seeds(doc, "")
        # columns: the seed runs' epochs; the references are read at the same passes
        self.assertIn("| run | val loss, 125 passes | val loss, 250 passes | state |", t)
        self.assertIn("| `seed-ours-s2` | 0.14600 | 0.14570 | finished |", t)
        self.assertLess(t.index("seed-ours-s2"), t.index("seed-prednet-s2"))
        self.assertIn("| `ours-quarter` | 0.13700 | 0.09100 | reference", t)
        self.assertNotIn("seed-", self.rt.block_curves(doc, ""))  # the curves table leaves them out

    def test_occupied_cells_rows_and_builds_without_them(self):
        doc = fixture()
        self.assertIn("has no occupied-cell counts", self.rt.block_occupied(doc, "test"))
        self.assertIn("not run yet", self.rt.block_occupied(doc, "nope"))

        def part(recall, mo):
            return {"gt_cells": 100, "held": int(100 * recall), "recall": recall, "mean_pred_mo": mo}
        # dynamic recall (step + 1) / 15: the 0.1 s and 1.5 s columns read steps 0 and 14
        steps = [{"static": part(0.9, 0.8), "dynamic": part((i + 1) / 15, 0.5), "predicted_cells": 90,
                  "precision": 0.95} for i in range(15)]
        doc["evaluations"][0]["models"]["ours"]["occupied_cells"] = {
            "static": part(0.05, 0.012), "dynamic": {"gt_cells": 0, "held": 0, "recall": None, "mean_pred_mo": None},
            "predicted_cells": 7, "precision": 0.5, "per_step": steps}
        t = self.rt.block_occupied(doc, "test")
        self.assertIn("| " + self.rt.name("ours") + " | 5.0 | 0.012 | – | – | 50.0 | 90.0 | 6.7 | 90.0 | 100.0 |", t)
        self.assertNotIn(self.rt.name("prednet"), t)  # evaluated without the counts: no row
        kept = load_script("collect-results").trim_model(doc["evaluations"][0]["models"]["ours"])
        self.assertEqual(kept["occupied_cells"]["static"]["mean_pred_mo"], 0.012)
        self.assertEqual(len(kept["occupied_cells"]["per_step"]), 15)
    def test_smgm_quality_rows_per_noise_model(self):
        doc = fixture()
        self.assertIn("not run yet", self.rt.block_smgm_quality(doc, ""))
        doc["noise"] = dict(doc["noise"], errors="grouped confusion", strength=0.1765)
        doc["noise_uniform"] = dict(doc["noise"], errors="uniform flips", strength=0.0747)

        def quality(acc, ego_share):
            return {"true": "true.h5", "observed_cells": 123456, "accuracy": acc, "miou_present": acc - 0.2,
                    "classes": {"car": {"iou": 0.99, "true_share": 0.05, "noisy_share": 0.05},
                                "ego_vehicle": {"iou": 0.1, "true_share": 0.015, "noisy_share": ego_share},
                                "pedestrian": {"iou": None, "true_share": 0.0, "noisy_share": 0.05}}}
        doc["smgm_quality"] = {"noisy": quality(0.95, 0.015), "uniform": quality(0.51, 0.125)}
        t = self.rt.block_smgm_quality(doc, "")
        grouped = next(line for line in t.splitlines() if line.startswith("| grouped confusion"))
        uniform = next(line for line in t.splitlines() if line.startswith("| uniform flips"))
        self.assertIn("| 59.5 % | 95.0 % | 75.0 % | 99.0 | – |", grouped)
        self.assertIn("| 12.5 % / 5.0 % (1.5 % / 0.0 %) |", uniform)
        self.assertIn("123,456 observed cells", t)
        n = self.rt.block_noise(doc, "")
        self.assertIn("| grouped confusion (the experiment's) | 0.5950 | 0.5951 | 0.9000 | 0.1765 |", n)
        self.assertIn("| uniform flips (comparison only) |", n)

    def test_per_step_rows_with_stderr_and_the_papers_curve(self):
        doc = fixture()
        doc["evaluations"][0]["curves"] = {"mse": "docs/results/test/mse.png"}
        p = self.rt.block_per_step(doc, "test mse")
        # ours' step 1: 0.02 * 1/8 -> 0.250 x10^-2, stderr 1e-4 -> 0.010
        self.assertIn("| 0.250 ±0.010 |", p)
        # the paper's PredNet at 0.1 s, 0.0107852705 -> 1.079 x10^-2, and its Ours at 1.5 s
        self.assertIn("| paper: " + self.rt.name("prednet") + " | 1.079 |", p)
        self.assertIn("| 4.696 |", p)
        self.assertIn("(results/test/mse.png)", p)

    def test_curves_at_matched_passes_and_best_of_stage_two(self):
        doc = fixture()
        self.assertIn("No training epoch", self.rt.block_curves(doc, ""))
        curve = [{"passes": p, "stage": 1, "val_loss": 1.0 / p} for p in range(500, 10001, 500)]
        curve += [{"passes": 10000 + p, "stage": 2, "val_loss": v} for p, v in ((250, 0.05), (500, 0.03), (750, 0.04))]
        doc["training"] = [
            {"name": "ours-x", "model": "ours", "val_curve": [{"passes": 125, "stage": 1, "val_loss": 0.5},
                                                             {"passes": 500, "stage": 1, "val_loss": 0.25}]},
            {"name": "prednet", "model": "prednet", "val_curve": curve},
            {"name": "untrained", "model": "prednet", "val_curve": []}]
        rows = self.rt.block_curves(doc, "").splitlines()
        self.assertEqual(len(rows), 4)  # header, rule, the two runs with epochs
        self.assertTrue(rows[2].startswith("| `prednet` | occupancy MAE | 0.0020 | 0.0010 | 0.0005 | 0.0004 |"))
        self.assertTrue(rows[2].endswith("| 0.0300 (500) |"))  # best stage-2 loss, at 500 stage-2 passes
        self.assertEqual(rows[3], "| `ours-x` | occupancy MAE | 0.2500 | – | – | – | – | – | – |")

    def test_fixes_gap_beside_the_pair_without_the_fix(self):
        doc = fixture()
        self.assertIn("No fix evaluated", self.rt.block_fixes(doc, ""))
        doc["fixes"] = [{"fix": "longer stage 2", "evaluation": "fix", "ours": "ours-s2", "prednet": "prednet-s2",
                         "reference": {"evaluation": "test", "ours": "ours", "prednet": "prednet"}},
                        {"fix": "wide", "evaluation": "fix-wide", "ours": "a", "prednet": "b",
                         "reference": {"evaluation": "variants", "ours": "a0", "prednet": "b0"}}]
        doc["evaluations"].append({"name": "fix", "models": {"ours-s2": model(0.03, 5.0, 0.002),
                                                             "prednet-s2": model(0.04, 4.0, 0.002)}})
        rows = self.rt.block_fixes(doc, "").splitlines()
        self.assertEqual(len(rows), 4)
        # ours 3.000 vs PredNet 4.000 (x10^-2): 25 % lower; IS 5 vs 4: -25 %; the reference pair of
        # the fixture's test evaluation: MSE 0.02 vs 0.025 = 20 %, IS 5 vs 6 = 16.7 %, dyn 1.6 vs 2 = 20 %
        self.assertEqual(rows[2], "| longer stage 2 | `fix` | 3.000 / 5.00 / 2.000 | 4.000 / 4.00 / 2.000 | "
                                  "25.0 % / -25.0 % / 0.0 % | 20.0 % / 16.7 % / 20.0 % (`ours` vs `prednet`) |")
        self.assertEqual(rows[3], "| wide | `fix-wide` (not run yet) | – | – | – | `variants` not run yet |")
        # with per-sample scores, each gap also in paired standard errors
        doc["evaluations"][-1]["paired"] = {"ours-s2": {"prednet-s2": {"mse": {"diff": 0.01, "stderr": 0.004,
                                                                               "samples": 9}}}}
        self.assertIn("| 25.0 % (2.5 se) / -25.0 % / 0.0 % |", self.rt.block_fixes(doc, "").splitlines()[2])

    def test_fix_changes_table_pairs_each_model_with_itself_without_the_fix(self):
        doc = fixture()
        doc["fixes"] = [{"fix": "longer stage 2", "evaluation": "fix", "ours": "ours-s2", "prednet": "prednet-s2",
                         "reference": {"evaluation": "test", "ours": "ours", "prednet": "prednet"}}]
        self.assertNotIn("What each fix changed", self.rt.block_fixes(doc, ""))  # no fix_changes record
        doc["fix_changes"] = [
            {"fix": "longer stage 2", "evaluation": "fix", "reference": "test", "models": {
                "ours": {"with": "ours-s2", "without": "ours", "without_mean": {"mse": 0.02},
                         "paired": {"mse": {"diff": 0.002, "stderr": 0.0005, "samples": 9}}}}},
            {"fix": "wide", "evaluation": "fix-wide", "reference": "variants", "models": {},
             "unpaired": "the two evaluations differ in samples"},
            {"fix": "dyn", "evaluation": "fix-dyn", "reference": "variants", "models": {}, "unpaired": "not run yet"}]
        rows = self.rt.block_fixes(doc, "").splitlines()
        # 0.002 lower of 0.02: a 10 % reduction, 4 paired standard errors; IS and dynamic MSE unpaired
        self.assertIn("| longer stage 2 | ours | `ours` (`test`) → `ours-s2` (`fix`) | 10.0 % (4.0 se) / – / – |", rows)
        self.assertIn("| wide | – | `variants` → `fix-wide` | not paired: the two evaluations differ in samples |",
                      rows)
        self.assertFalse(any(r.startswith("| dyn |") for r in rows))  # not run yet: no row
        self.assertNotIn("PredNet without it", "\n".join(rows))  # no fix with against_unfixed
        # ours with the fix against the untouched PredNet: 0.001 of 0.025 lower is 4 %, 2 se
        doc["fix_changes"][0]["against_unfixed"] = {
            "ours": "ours-s2", "prednet": "prednet", "prednet_mean": {"mse": 0.025, "is": 6.0},
            "paired": {"mse": {"diff": 0.001, "stderr": 0.0005, "samples": 9}}}
        rows = self.rt.block_fixes(doc, "").splitlines()
        self.assertIn("| longer stage 2 | `ours-s2` (`fix`) | `prednet` (`test`) | 4.0 % (2.0 se) / – / – |", rows)

    def test_ablations_list_missing_evaluations(self):
        doc = fixture()
        doc["ablations"] = [{"model": "ours", "evaluation": "test"},
                            {"model": "ours-4label", "evaluation": "test-variants"}]
        a = self.rt.block_ablations(doc, "")
        self.assertIn("| " + self.rt.name("ours") + " | `test` | 2.000 ± 0.010 [0.0002] |", a)
        self.assertIn("`test-variants` (not run yet) | – | – | – | 2.93 ± 0.0010 |", a)

    def test_verdict_is_provisional_until_every_model_finished(self):
        doc = fixture()
        v = self.rt.block_verdict(doc, "")
        self.assertIn("provisional", v)
        self.assertIn("MSE lower by 20.0 %", v)
        doc["training"] = [{"name": "ours", "state": "finished"}, {"name": "prednet", "state": "finished"}]
        self.assertIn("all learned models at their full budget", self.rt.block_verdict(doc, ""))
        doc["evaluations"] = []
        self.assertIn("not yet answerable", self.rt.block_verdict(doc, ""))

    def test_verdict_states_the_paired_difference_and_whether_it_is_noise(self):
        doc = fixture()
        doc["evaluations"][0]["paired"] = {"ours": {"prednet": {
            "mse": {"diff": 0.005, "stderr": 0.001, "samples": 40},   # 5 standard errors
            "is": {"diff": 1.0, "stderr": 0.8, "samples": 40}}}}      # 1.25: within noise
        v = self.rt.block_verdict(doc, "")
        self.assertIn("MSE lower by 20.0 % (paired over 40 samples: 0.500 ± 0.100 ×10⁻², 5.0 standard errors)", v)
        self.assertIn("IS lower by 16.7 % (paired over 40 samples: 1.000 ± 0.800, 1.2 standard errors, within noise)",
                      v)
        self.assertIn("dynamic MSE lower by 20.0 % (as", v)  # no paired figure: the plain reduction only
        self.assertIn("not evidence either way", v)

    def test_qualitative_names_the_missing_manoeuvre(self):
        doc = fixture()
        doc["evaluations"][0]["qualitative"] = [
            {"sample": 3, "file": "docs/results/test/qualitative_3.png", "kind": "straight",
             "yaw_change_deg": 1.0, "distance_m": 20.0, "scenario": "arterial"}]
        q = self.rt.block_qualitative(doc, "test")
        self.assertIn("(results/test/qualitative_3.png)", q)
        self.assertIn("none is turning", q)

    def test_semantic_input_rows_are_named_after_their_model(self):
        self.assertEqual(self.rt.name("ours-oracle-semantics"),
                         self.rt.name("ours") + ", true future SMGM in R₀ (oracle)")
        self.assertEqual(self.rt.name("ours-quarter-persistence-semantics"),
                         self.rt.name("ours-quarter") + ", semantic persistence in R₀")
        self.assertEqual(self.rt.name("semantics"), "semantics")

    def test_missing_evaluation_says_so(self):
        self.assertIn("not run yet", self.rt.block_table(fixture(), "heldout"))

    def test_check_detects_a_stale_document(self):
        with tempfile.TemporaryDirectory() as d:
            m, t, o = (os.path.join(d, x) for x in ("m.json", "t.md", "o.md"))
            with open(m, "w") as f:
                json.dump(fixture(), f)
            with open(t, "w") as f:
                f.write("# T\n<!-- @table test -->\n<!-- @reductions test -->\n")
            script = os.path.join(ROOT, "scripts", "results-tables")
            base = [sys.executable, script, "--metrics", m, "--template", t, "--out", o]
            self.assertEqual(subprocess.run(base).returncode, 0)
            self.assertEqual(subprocess.run(base + ["--check"], stdout=subprocess.DEVNULL).returncode, 0)
            with open(o, "a") as f:
                f.write("hand edit\n")
            self.assertEqual(subprocess.run(base + ["--check"], stdout=subprocess.DEVNULL,
                                            stderr=subprocess.DEVNULL).returncode, 1)

    def test_unknown_block_is_an_error(self):
        with self.assertRaises(SystemExit):
            self.rt.render(fixture(), "<!-- @nonsense -->\n")


class CollectResults(unittest.TestCase):
    def test_training_passes_rates_and_remaining(self):
        cr = load_script("collect-results")
        with tempfile.TemporaryDirectory() as run:
            os.makedirs(os.path.join(run, "models"))
            with open(os.path.join(run, "models", "prednet.meta.json"), "w") as f:
                json.dump({"model": "prednet", "data": "d.h5", "config": "c.yaml",
                           "budget": {"stage1": 100, "stage2": 20}}, f)
            log = {"epochs": [{"stage": 1, "epoch": 0, "sequences": 10, "seconds": 5.0, "val_loss": 0.3, "best": True},
                              {"stage": 1, "epoch": 1, "sequences": 10, "seconds": 5.0, "val_loss": 0.4, "best": False}]}
            with open(os.path.join(run, "models", "prednet.log.json"), "w") as f:
                json.dump(log, f)
            t = cr.training(run)
            self.assertEqual(len(t), 1)
            self.assertEqual(t[0]["done"], {"stage1": 20, "stage2": 0})
            self.assertAlmostEqual(t[0]["rate_seq_per_s"], 2.0)
            self.assertAlmostEqual(t[0]["remaining_s"], 50.0)  # (120 - 20) / 2
            self.assertAlmostEqual(t[0]["best_val_loss"], 0.3)
            self.assertTrue(t[0]["state"].startswith("in progress"))
            self.assertAlmostEqual(t[0]["recent_rates"]["stage1"], 2.0)
            self.assertEqual(t[0]["val_curve"], [{"passes": 10, "stage": 1, "val_loss": 0.3},
                                                 {"passes": 20, "stage": 1, "val_loss": 0.4}])
            self.assertNotIn("train_sequences", t[0])
            self.assertNotIn("class_weights", t[0])
            # the log's subset of the split and class weights travel with the record
            log2 = dict(log, train_sequences={"used": 5, "of": 9},
                        class_weights={"method": "median_frequency", "cells": [3, 1], "weights": [0.5, 1.5]})
            with open(os.path.join(run, "models", "prednet.log.json"), "w") as f:
                json.dump(log2, f)
            t2 = cr.training(run)
            self.assertEqual(t2[0]["train_sequences"], {"used": 5, "of": 9})
            self.assertEqual(t2[0]["class_weights"]["weights"], [0.5, 1.5])
            with open(os.path.join(run, "models", "prednet.log.json"), "w") as f:
                json.dump(log, f)
            # compute: time used so far + the remaining passes at the run's recent rate, stage 2
            # at the probe's (no stage-2 epoch yet)
            with open(os.path.join(run, "plan.json"), "w") as f:
                json.dump({"training": [{"name": "prednet", "modules": ["prednet"],
                                         "budget": {"stage1": 100, "stage2": 20}}]}, f)
            os.makedirs(os.path.join(run, "probe"))
            with open(os.path.join(run, "probe", "prednet.log.json"), "w") as f:
                json.dump({"epochs": [{"stage": 1, "sequences": 8, "seconds": 2.0},
                                      {"stage": 2, "sequences": 8, "seconds": 8.0}]}, f)
            c = cr.compute(run, {}, t)
            row = next(r for r in c["steps"] if r["name"] == "train prednet")
            self.assertAlmostEqual(row["estimate_s"], 10.0 + 80 / 2.0 + 20 / 1.0)


    def test_paired_differences_over_the_same_samples(self):
        cr = load_script("collect-results")
        ours = {"per_sample": {"mse": [1.0, 2.0, 3.0, 4.0], "is": [1.0], "dynamic_mse": [0.1, 0.2, 0.3, 0.4]}}
        prednet = {"per_sample": {"mse": [2.0, 2.5, 4.0, 4.5], "is": [2.0], "dynamic_mse": [0.1, 0.2, 0.3]}}
        p = cr.paired({"ours": ours, "prednet": prednet, "persistence": {}}, {})
        self.assertEqual(list(p), ["ours"])
        self.assertEqual(list(p["ours"]), ["prednet"])  # rows without per-sample scores are skipped
        mse = p["ours"]["prednet"]["mse"]  # differences 1.0, 0.5, 1.0, 0.5
        self.assertAlmostEqual(mse["diff"], 0.75)
        self.assertAlmostEqual(mse["stderr"], (1 / 12) ** 0.5 / 2)  # sample variance 1/12, n = 4
        self.assertEqual(mse["samples"], 4)
        self.assertNotIn("is", p["ours"]["prednet"])           # one sample: no standard error
        self.assertNotIn("dynamic_mse", p["ours"]["prednet"])  # different sample counts: not paired
        renamed = cr.paired({"ours": ours, "b": prednet}, {"b": "prednet-quarter"})
        self.assertIn("prednet-quarter", renamed["ours"])
        # ours rows are compared with each other too (semantic inputs, variants)
        both = cr.paired({"ours": ours, "ours-oracle-semantics": prednet}, {})
        self.assertAlmostEqual(both["ours"]["ours-oracle-semantics"]["mse"]["diff"], 0.75)
        self.assertAlmostEqual(both["ours-oracle-semantics"]["ours"]["mse"]["diff"], -0.75)

    def test_entries_whose_run_files_are_gone_are_carried_and_marked(self):
        cr = load_script("collect-results")
        prev = fixture()
        prev["status"]["as_of"] = "earlier"
        prev["training"] = [{"name": "prednet", "state": "finished"}, {"name": "ours", "state": "in progress"}]
        prev["compute"]["steps"] = [{"name": "data-noisy", "state": "done", "estimate_s": 100.0},
                                    {"name": "train ours", "state": "in progress", "estimate_s": 1000.0}]
        doc = {"datasets": [], "training": [{"name": "ours", "state": "not started"}], "evaluations": [],
               "ablations": [], "fixes": [], "noise": None, "noise_uniform": None, "smgm_quality": None,
               "compute": {"steps": [{"name": "train ours", "state": "pending", "estimate_s": 2000.0}],
                           "machine": None}}
        pairs = {"a": "noisy.h5", "b": "noisy-uniform.h5", "identical": True, "splits": {}}
        prev["datasets"] = [{"name": "noisy", "content_hash": "h1", "pairs": pairs},
                            {"name": "heldout", "content_hash": "h2", "pairs": pairs}]
        prev["datasets"].append({"name": "true", "content_hash": "h3", "pairs": pairs})
        doc["datasets"] = [{"name": "noisy", "state": "done", "content_hash": "h1", "content_hash_measured": True,
                            "pairs": None},
                           {"name": "heldout", "state": "done", "content_hash": "other", "content_hash_measured": True,
                            "pairs": None},
                           # a hash only named by checkpoint headers is not a measurement of this file
                           {"name": "true", "state": "done", "content_hash": "h3", "content_hash_measured": False,
                            "pairs": None}]
        carried = cr.carry_over(doc, prev)
        # a dataset remade bit for bit keeps the earlier pair check; a different one does not
        self.assertEqual(doc["datasets"][0]["pairs"]["carried"], "earlier")
        self.assertIsNone(doc["datasets"][1]["pairs"])
        self.assertIsNone(doc["datasets"][2]["pairs"])
        self.assertNotIn("datasets", carried)
        # what the run folder produces again replaces the earlier entry; the rest is kept, marked
        self.assertEqual([t["name"] for t in doc["training"]], ["ours", "prednet"])
        self.assertNotIn("carried", doc["training"][0])
        self.assertEqual(doc["training"][1]["carried"], "earlier")
        self.assertEqual(doc["evaluations"][0]["name"], "test")
        self.assertEqual(doc["noise"]["carried"], "earlier")
        self.assertEqual(doc["ablations"], [{"model": "ours", "evaluation": "test", "carried": "earlier"}])
        self.assertAlmostEqual(doc["compute"]["total_estimate_s"], 2100.0)
        self.assertEqual(carried["training"], ["prednet"])
        self.assertEqual(carried["compute"], ["data-noisy"])
        doc["carried"] = carried
        notes = cr.auto_notes(doc)
        self.assertIn("training: prednet", notes[-1])
        # the counts are of this machine's run folder: the carried prednet is not "finished" here
        self.assertIn("Training on this machine: 0 module runs started, 0 finished", " ".join(notes))
        dropped = {"datasets": [], "training": [], "evaluations": [], "ablations": [], "fixes": [],
                   "noise": None, "noise_uniform": None, "smgm_quality": None, "compute": {"steps": []}}
        cr.carry_over(dropped, prev, drop={"prednet"})
        self.assertEqual([t["name"] for t in dropped["training"]], ["ours"])
        self.assertEqual(cr.carry_over(doc, None), {})
        rt = load_script("results-tables")
        table = rt.block_training(doc, None)
        self.assertIn("| finished (record of earlier; its files were lost with the machine) |", table)
        self.assertIn("| not started |", table)

    def test_a_retrained_run_is_compared_with_the_lost_one(self):
        cr, rt = load_script("collect-results"), load_script("results-tables")
        curve = [{"passes": 500 * (i + 1), "stage": 1, "val_loss": 1.0 / (i + 1)} for i in range(4)]
        prev = {"status": {"as_of": "lost"}, "training": [{"name": "ours", "state": "in progress", "val_curve": curve}]}
        rerun = [dict(curve[0]), dict(curve[1], val_loss=0.51)]
        doc = {"datasets": [], "evaluations": [], "ablations": [], "fixes": [], "compute": {"steps": []},
               "training": [{"name": "ours", "state": "in progress", "val_curve": rerun}]}
        cr.carry_over(doc, prev)
        self.assertEqual(doc["training"][0]["previous_run"], {"as_of": "lost", "val_curve": curve,
                                                              "state": "in progress"})
        self.assertIn("| `ours` | lost | 4 / 2 | 2 | 1 | 1000 passes: 0.5 / 0.51 |", rt.block_reruns(doc, None))
        # the next collection keeps the lost curve; a plain resume (a longer curve) records none
        again = {"datasets": [], "evaluations": [], "ablations": [], "fixes": [], "compute": {"steps": []},
                 "training": [{"name": "ours", "state": "in progress", "val_curve": curve + curve}]}
        cr.carry_over(again, doc | {"status": {"as_of": "later"}})
        self.assertEqual(again["training"][0]["previous_run"]["as_of"], "lost")
        fresh = {"datasets": [], "evaluations": [], "ablations": [], "fixes": [], "compute": {"steps": []},
                 "training": [{"name": "ours", "state": "in progress", "val_curve": curve + curve}]}
        cr.carry_over(fresh, prev)
        self.assertNotIn("previous_run", fresh["training"][0])
        # a lost run carried in an earlier collection keeps the date of its own record
        prev["training"][0]["carried"] = "session 9"
        late = {"datasets": [], "evaluations": [], "ablations": [], "fixes": [], "compute": {"steps": []},
                "training": [{"name": "ours", "state": "in progress", "val_curve": rerun}]}
        cr.carry_over(late, prev)
        self.assertEqual(late["training"][0]["previous_run"]["as_of"], "session 9")
        self.assertIn("No run has been retrained", rt.block_reruns({"training": []}, None))

    def test_a_step_not_started_here_keeps_the_lost_machines_wall_time(self):
        cr = load_script("collect-results")
        prev = {"status": {"as_of": "session 9"},
                "compute": {"steps": [{"name": "train ours-4label", "state": "finished", "wall_s": 5664.0,
                                       "estimate_s": 5664.0},
                                      {"name": "train ours", "state": "in progress", "wall_s": 900.0}]}}
        doc = {"datasets": [], "training": [], "evaluations": [], "ablations": [], "fixes": [],
               "compute": {"steps": [{"name": "train ours-4label", "state": "pending", "wall_s": None,
                                      "estimate_s": 5000.0},
                                     {"name": "train ours", "state": "pending", "wall_s": None, "estimate_s": 20.0}]}}
        carried = cr.carry_over(doc, prev)
        rows = {r["name"]: r for r in doc["compute"]["steps"]}
        self.assertEqual(rows["train ours-4label"]["wall_s"], 5664.0)
        self.assertEqual(rows["train ours-4label"]["carried"], "session 9")
        # an unfinished step of the lost machine is no measurement of the whole step
        self.assertIsNone(rows["train ours"]["wall_s"])
        self.assertEqual(carried["compute"], ["train ours-4label"])
        self.assertAlmostEqual(doc["compute"]["total_estimate_s"], 5684.0)

    def test_restored_records_of_a_file_not_remade_yet_are_no_entry(self):
        cr = load_script("collect-results")
        with tempfile.TemporaryDirectory() as tmp:
            d = os.path.join(tmp, "data")
            os.makedirs(d)
            for name in ("noisy", "true"):  # run-state restores meta and stats, not the files
                with open(os.path.join(d, name + ".meta.json"), "w") as f:
                    json.dump({"scenarios": ["a"], "command": "generate"}, f)
                with open(os.path.join(d, name + ".stats.json"), "w") as f:
                    json.dump({"windows": [7, 2, 1]}, f)
            open(os.path.join(d, "noisy.h5"), "w").close()
            self.assertEqual([(e["name"], e["state"]) for e in cr.datasets(tmp)], [("noisy", "done")])

    def test_an_unreadable_or_missing_record_is_refused(self):
        cr = load_script("collect-results")
        with tempfile.TemporaryDirectory() as tmp:
            run, figs, png = scratch_figures(tmp, "test")
            record = os.path.join(tmp, "results", "metrics.json")
            os.makedirs(os.path.dirname(record))
            with collect_env(cr, figs, record):
                for content in (None, "<<<<<<< HEAD\n{"):
                    if content is not None:
                        with open(record, "w") as f:
                            f.write(content)
                    sys.argv = ["collect-results", "--run", run, "--out", record, "--as-of", "now"]
                    with self.assertRaises(SystemExit) as e:
                        cr.main()
                    self.assertEqual(e.exception.code, 2)
                    self.assertTrue(os.path.exists(png))
                sys.argv = ["collect-results", "--run", run, "--out", os.path.join(tmp, "x.json"),
                            "--carry", os.path.join(tmp, "nope.json")]
                with self.assertRaises(SystemExit) as e:
                    cr.main()
                self.assertEqual(e.exception.code, 2)
            with open(record) as f:
                self.assertEqual(f.read(), content)  # the damaged record is left as it was

    def test_a_side_record_leaves_the_published_figures_alone(self):
        # `scripts/reproduce --estimate` writes a record into the run folder; with no
        # previous record there, nothing is carried, and pruning docs/results/ against it
        # deleted every carried evaluation's committed figures
        cr = load_script("collect-results")
        with tempfile.TemporaryDirectory() as tmp:
            run, figs, kept = scratch_figures(tmp, "baselines-test")
            side = os.path.join(tmp, "side", "metrics.json")
            with collect_env(cr, figs, os.path.join(tmp, "results", "metrics.json")):
                sys.argv = ["collect-results", "--run", run, "--out", side, "--as-of", "now"]
                self.assertEqual(cr.default_figures(cr.RECORD), figs)
                self.assertEqual(cr.default_figures(side), os.path.join(tmp, "side", "figures"))
                self.assertEqual(cr.main(), 0)
            self.assertTrue(os.path.exists(kept))
            self.assertTrue(os.path.exists(side))

    def test_a_restored_evaluation_keeps_its_published_figures(self):
        cr = load_script("collect-results")
        with tempfile.TemporaryDirectory() as tmp:
            run, figs = os.path.join(tmp, "run"), os.path.join(tmp, "figs")
            os.makedirs(os.path.join(run, "eval", "test"))
            os.makedirs(os.path.join(figs, "test"))
            with open(os.path.join(run, "eval", "test.meta.json"), "w") as f:
                json.dump({"title": "Test"}, f)
            with open(os.path.join(run, "eval", "test", "metrics.json"), "w") as f:  # metrics, no images
                json.dump({"models": {}, "model_order": [], "samples": 1}, f)
            for fn in ("qualitative_3.png", "curve_mse.png", "stale.png"):
                open(os.path.join(figs, "test", fn), "w").close()
            earlier = {"name": "test", "qualitative": [{"sample": 3, "file": "docs/results/test/qualitative_3.png"}],
                       "curves": {"curve_mse": "docs/results/test/curve_mse.png"}}
            old_figures, cr.FIGURES = cr.FIGURES, figs
            try:
                ev = cr.evaluations(run, keep_figures=[earlier])
            finally:
                cr.FIGURES = old_figures
            self.assertEqual(ev[0]["qualitative"], earlier["qualitative"])
            self.assertEqual(ev[0]["curves"], earlier["curves"])
            self.assertEqual(sorted(os.listdir(os.path.join(figs, "test"))), ["curve_mse.png", "qualitative_3.png"])

    def test_fix_changes_pair_only_evaluations_of_the_same_samples(self):
        cr = load_script("collect-results")

        def ev(name, models, data="d.h5", samples=3):
            d = os.path.join(run, "eval")
            os.makedirs(os.path.join(d, name), exist_ok=True)
            with open(os.path.join(d, name + ".meta.json"), "w") as f:
                json.dump({"title": name, "data": data}, f)
            with open(os.path.join(d, name, "metrics.json"), "w") as f:
                json.dump({"split": "test", "samples": samples, "data": data, "model_order": list(models),
                           "models": {k: {"mse": {"mean": sum(v) / len(v)}, "per_sample": {"mse": v}}
                                      for k, v in models.items()}}, f)

        with tempfile.TemporaryDirectory() as tmp:
            run = os.path.join(tmp, "run")
            pers = [0.5, 0.6, 0.7]
            ev("test", {"ours": [0.3, 0.4, 0.5], "prednet": [0.3, 0.3, 0.3], "persistence": pers})
            ev("fix", {"ours-s2": [0.2, 0.4, 0.3], "prednet-s2": [0.3, 0.3, 0.3], "persistence": pers})
            ev("other", {"ours-s2": [0.2, 0.4, 0.3], "prednet-s2": [0.3, 0.3, 0.3], "persistence": [0.5, 0.6, 0.8]})
            ev("other-data", {"ours-s2": [0.2, 0.4, 0.3], "persistence": pers}, data="e.h5")
            fixes = [{"fix": f, "evaluation": f, "ours": "ours-s2", "prednet": "prednet-s2",
                      "reference": {"evaluation": "test", "ours": "ours", "prednet": "prednet"}}
                     for f in ("fix", "other", "other-data", "missing")]
            got = cr.fix_changes(run, fixes)
            same_prednet = cr.fix_changes(run, [dict(fixes[0], prednet="prednet")])
        o = got[0]["models"]["ours"]
        self.assertEqual((o["with"], o["without"]), ("ours-s2", "ours"))
        # (without - with) per sample: 0.1, 0.0, 0.2 -> mean 0.1, stderr 0.1 / sqrt(3)
        self.assertAlmostEqual(o["paired"]["mse"]["diff"], 0.1)
        self.assertAlmostEqual(o["paired"]["mse"]["stderr"], 0.1 / 3 ** 0.5)
        self.assertAlmostEqual(o["without_mean"]["mse"], 0.4)
        self.assertAlmostEqual(got[0]["models"]["prednet"]["paired"]["mse"]["diff"], 0.0)
        self.assertIn("persistence's per-sample scores", got[1]["unpaired"])
        self.assertIn("data", got[2]["unpaired"])
        self.assertEqual(got[3]["unpaired"], "not run yet")
        self.assertFalse(any(g["models"] for g in got[1:]))
        # ours-s2 against the PredNet without the fix: (prednet - ours-s2) = 0.1, -0.1, 0.0
        x = got[0]["against_unfixed"]
        self.assertEqual((x["ours"], x["prednet"]), ("ours-s2", "prednet"))
        self.assertAlmostEqual(x["paired"]["mse"]["diff"], 0.0)
        self.assertAlmostEqual(x["paired"]["mse"]["stderr"], 0.1 / 3 ** 0.5)
        self.assertAlmostEqual(x["prednet_mean"]["mse"], 0.3)
        # a fix that leaves PredNet as it was has no such entry (the first table holds that gap)
        self.assertNotIn("against_unfixed", same_prednet[0])

    def test_paired_block_rows_and_missing_scores(self):
        rt = load_script("results-tables")
        doc = fixture()
        self.assertIn("no per-sample scores", rt.block_paired(doc, "test"))
        doc["evaluations"][0]["paired"] = {"ours": {"prednet": {
            "mse": {"diff": 0.005, "stderr": 0.001, "samples": 40}}}}
        t = rt.block_paired(doc, "test")
        self.assertIn("| " + rt.name("ours") + " | " + rt.name("prednet") + " | 0.500 ± 0.100 (5.0) | – | – |", t)
        self.assertIn("not run yet", rt.block_paired(doc, "nope"))


class VerifyModels(unittest.TestCase):
    def test_reads_the_block_export_models_writes(self):
        vm = load_script("verify-models")
        with tempfile.TemporaryDirectory() as d:
            doc = os.path.join(d, "MODELS.md")
            with open(doc, "w") as f:
                f.write("# x\n<!-- verify-models:begin (x) -->\n```json\n{\"tolerance\": 0.0001, \"models\": {}}\n"
                        "```\n<!-- verify-models:end -->\n")
            self.assertEqual(vm.recorded(doc)["tolerance"], 1e-4)
            with open(doc, "w") as f:
                f.write("# no block\n")
            with self.assertRaises(ValueError):
                vm.recorded(doc)


if __name__ == "__main__":
    unittest.main()


def motion_entry(mse, is_, dyn, held, seen):
    m = {k: {"mean": v, "stderr": v / 10, "per_step": [v] * 15} for k, v in
         (("mse", mse), ("is", is_), ("dynamic_mse", dyn))}
    m.update({"kind": "model", "latency_ms": 50.0, "object_persistence": {},
              "object_persistence_all": {"held": [held] * 3, "seen": [seen] * 3,
                                         "rate": [held / seen] * 3}})
    return m


class MotionBlocks(unittest.TestCase):
    """scripts/results-tables' @motion blocks on a small results/motion.json."""

    def setUp(self):
        self.rt = load_script("results-tables")
        p = {"diff": 0.003, "stderr": 0.001, "samples": 10}
        doc = {"trainings": [], "shipped": {"ours-motion": {"name": "ours-motion-s1", "val_loss": 0.08},
                                            "prednet-motion": {"name": "prednet-motion-s1", "val_loss": 0.09}},
               "datasets": {"noisy": {
                   "title": "test split", "data": "d.h5", "samples": 10, "step_seconds": [0.1 * (i + 1) for i in range(15)],
                   "model_order": ["ours-motion-s1", "prednet-motion-s1", "prednet", "constant_velocity", "abl-no-flow"],
                   "models": {"ours-motion-s1": motion_entry(0.02, 12.0, 0.0015, 30, 100),
                              "prednet-motion-s1": motion_entry(0.021, 13.0, 0.0016, 20, 100),
                              "prednet": motion_entry(0.03, 20.0, 0.0025, 10, 100),
                              "constant_velocity": motion_entry(0.025, 14.0, 0.0014, 12, 100),
                              "abl-no-flow": motion_entry(0.023, 15.0, 0.002, 5, 100)},
                   "seeds": {}, "paired": {"ours-motion-s1": {"prednet-motion-s1": {k: p for k in
                                                                                   ("mse", "is", "dynamic_mse")}},
                                           "abl-no-flow": {"ours-motion-s1": {"mse": p}}}}}}
        self.tmp = tempfile.TemporaryDirectory()
        self.rt.MOTION_FILE = os.path.join(self.tmp.name, "motion.json")
        with open(self.rt.MOTION_FILE, "w", encoding="utf-8") as f:
            json.dump(doc, f)

    def tearDown(self):
        self.tmp.cleanup()

    def test_targets_state_each_figure_and_whether_it_is_met(self):
        t = self.rt.block_motion({}, "targets noisy")
        self.assertIn("| MSE ≥ 20 % below the paper-faithful PredNet | 2.000 vs 3.000 ×10⁻²: 33.3 % lower | **yes** |", t)
        self.assertIn("| dynamic MSE below constant velocity | 1.500 vs 1.400 ×10⁻³ | no |", t)
        self.assertIn("30/100 (30.0 %) vs 10/100 (10.0 %) | **yes** |", t)  # 3 x PredNet's rate
        self.assertIn("(3.0 se) | **yes** |", t)

    def test_paired_and_ablations_split_the_candidates(self):
        paired = self.rt.block_motion({}, "paired noisy")
        abl = self.rt.block_motion({}, "ablations noisy")
        self.assertIn("Ours-motion (motion-aware, semantics), seed 1 | PredNet-motion", paired)
        self.assertNotIn("without the flow head", paired)
        self.assertIn("| Ours-motion without the flow head (ablation) | Ours-motion (motion-aware, semantics), seed 1 | "
                      "0.300 ± 0.100 (3.0) | – | – |", abl)

    def test_missing_dataset_and_unknown_block(self):
        self.assertIn("not evaluated yet", self.rt.block_motion({}, "table heldout"))
        with self.assertRaises(SystemExit):
            self.rt.block_motion({}, "bogus noisy")
