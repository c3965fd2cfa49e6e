"""Unit tests of scripts/suite-spread on synthetic `ogmsim regress` summaries
(run by CTest as `suite_spread_unit`, label unit)."""
import importlib.machinery
import importlib.util
import os
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def load_script(name):
    loader = importlib.machinery.SourceFileLoader(name.replace("-", "_"), os.path.join(ROOT, "scripts", name))
    mod = importlib.util.module_from_spec(importlib.util.spec_from_loader(loader.name, loader))
    loader.exec_module(mod)
    return mod


def summary(mse, ref, held, seen, passed=True):
    return {"cases": [
        {"name": "a", "checks": [
            {"name": "metric.mse", "bound": f"max_ratio 1.6 x persistence {ref}", "value": mse, "reference": ref,
             "pass": passed, "message": "metric.mse: value ..."},
            {"name": "persistence.car.0.1s", "bound": "min 0.4", "value": held, "reference": 0.9, "pass": True,
             "message": f"persistence.car.0.1s: value {held} within min 0.4 ({seen} moving objects seen)"}]},
        {"name": "b", "checks": [{"name": "determinism", "bound": "identical", "value": 0, "pass": True,
                                  "message": "ok"}]}]}


class SuiteSpread(unittest.TestCase):
    def setUp(self):
        self.ss = load_script("suite-spread")

    def test_ratio_bounds_are_read_against_the_reference(self):
        rows = self.ss.spread([summary(0.02, 0.016, 0.8, 24), summary(0.03, 0.04, 0.9, 12)], None, ["a"])
        mse = next(r for r in rows if r["check"] == "metric.mse")
        self.assertAlmostEqual(mse["values"][0], 1.25)
        self.assertAlmostEqual(mse["values"][1], 0.75)
        car = next(r for r in rows if r["check"] == "persistence.car.0.1s")
        self.assertEqual(car["values"], [0.8, 0.9])  # absolute bound: the value itself
        self.assertEqual(car["seen"], [24, 12])
        self.assertFalse(any(r["case"] == "b" for r in rows))  # only the asked cases

    def test_faulty_values_and_failing_healthy_runs(self):
        rows = self.ss.spread([summary(0.02, 0.016, 0.8, 24), summary(0.05, 0.02, 0.7, 30, passed=False)],
                              summary(0.16, 0.016, 0.0, 24, passed=False), ["a"])
        mse = next(r for r in rows if r["check"] == "metric.mse")
        self.assertEqual(mse["failed"], 1)
        self.assertAlmostEqual(mse["faulty"], 10.0)
        md = self.ss.markdown(rows, 2, "untrained_model")
        self.assertIn("| a | `metric.mse` | max_ratio 1.6 x persistence | 1.25–2.5 | – | 10 | 1 |", md)
        self.assertIn("| a | `persistence.car.0.1s` | min 0.4 | 0.7–0.8 | 24–30 | 0 | 0 |", md)
        self.assertIn("`untrained_model`", md.splitlines()[0])

    def test_a_case_not_in_the_suite_is_an_error(self):
        with self.assertRaisesRegex(ValueError, "case 'zz' is not in the suite"):
            self.ss.spread([summary(0.02, 0.016, 0.8, 24)], None, ["a", "zz"])

    def test_bad_input_exits_2(self):
        self.assertEqual(self.ss.main(["--case", "a", "--out", "/tmp/ss-unit", "--suite", "/no/such.yaml"]), 2)
        self.assertEqual(self.ss.main(["--case", "a", "--out", "/tmp/ss-unit", "--ogmsim", "/no/ogmsim"]), 2)


if __name__ == "__main__":
    unittest.main()
