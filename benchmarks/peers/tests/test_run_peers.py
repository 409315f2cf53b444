#!/usr/bin/python3
"""Checks of run_peers.py that need neither LAMMPS, LIGGGHTS nor powdem (seconds, stdlib only).

    python3 benchmarks/peers/tests/test_run_peers.py

fixtures/*.log are real logs of the timed deck (--quick: 200 warm-up + 2000 timed steps, N = 500)
from LAMMPS 29Sep2021u2 on 1 rank and LIGGGHTS 3.8.0 on 2 ranks; fake_powdem_scene_bench is a
stand-in with invented numbers, not powdem. Not part of ctest (benchmarks are not).
"""
import importlib.util
import json
import os
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

TESTS = Path(__file__).resolve().parent
SCRIPT = TESTS.parent / "run_peers.py"
FAKE = TESTS / "fake_powdem_scene_bench"
spec = importlib.util.spec_from_file_location("run_peers", SCRIPT)
rp = importlib.util.module_from_spec(spec)
spec.loader.exec_module(rp)


def fixture(name):
    return (TESTS / "fixtures" / name).read_text()


class PeerLogs(unittest.TestCase):
    def test_lammps_timed_run_is_the_second_loop_time(self):
        r = rp.parse_peer_log(fixture("lammps_N500_ranks1.log"), 500, 2000, "fixture")
        self.assertEqual(r["loop_s"], 0.212628)       # not the warm-up's 0.0220219
        self.assertEqual(r["procs"], 1)
        self.assertAlmostEqual(r["us_per_particle_step"], 0.212628 / (500 * 2000) * 1e6)
        self.assertEqual(r["Z"], 7.580)
        self.assertAlmostEqual(r["ns_per_contact_step"], r["us_per_particle_step"] * 1e3 / 3.79)
        self.assertEqual(r["pair_percent"], 86.57)
        self.assertEqual(r["phi_end"], 0.7005)

    def test_liggghts_log_with_finish_time_and_its_pair_line(self):
        r = rp.parse_peer_log(fixture("liggghts_N500_ranks2.log"), 500, 2000, "fixture")
        self.assertEqual(r["loop_s"], 0.229121)
        self.assertEqual(r["procs"], 2)
        self.assertAlmostEqual(r["Z"], 7.588)
        self.assertAlmostEqual(r["P"], 278944855.66, places=1)
        self.assertAlmostEqual(r["pair_percent"], 64.0997)

    def test_other_step_count_is_refused(self):
        with self.assertRaisesRegex(rp.RunError, "2000 steps with 500 atoms, expected 20000"):
            rp.parse_peer_log(fixture("lammps_N500_ranks1.log"), 500, 20000, "fixture")

    def test_run_that_stopped_early_is_refused(self):
        text = fixture("lammps_N500_ranks1.log")
        cut = text[:text.index("Loop time of 0.212628")]
        with self.assertRaisesRegex(rp.RunError, "1 'Loop time' lines"):
            rp.parse_peer_log(cut, 500, 2000, "fixture")
        no_mark = text[:text.index("BENCH N=500 skin")]
        with self.assertRaisesRegex(rp.RunError, "no 'BENCH' line"):
            rp.parse_peer_log(no_mark, 500, 2000, "fixture")


class PowdemJson(unittest.TestCase):
    GOOD = {"us_per_particle_step": 0.08, "ns_per_contact_step": 21.0, "coordination": 7.5,
            "mean_pressure": 2.8e8, "threads": 1, "density_end": 0.7004}

    def test_agreed_keys(self):
        r = rp.parse_powdem_json(json.dumps(self.GOOD), 1, "fixture")
        self.assertEqual((r["us_per_particle_step"], r["Z"], r["P"], r["phi_end"]),
                         (0.08, 7.5, 2.8e8, 0.7004))

    def test_missing_key_is_named(self):
        data = dict(self.GOOD)
        del data["coordination"]
        with self.assertRaisesRegex(rp.RunError, "lacks coordination"):
            rp.parse_powdem_json(json.dumps(data), 1, "fixture")

    def test_development_key_mean_pressure_pa_is_accepted_with_a_warning(self):
        data = dict(self.GOOD)
        data["mean_pressure_pa"] = data.pop("mean_pressure")
        self.assertEqual(rp.parse_powdem_json(json.dumps(data), 1, "fixture")["P"], 2.8e8)

    def test_thread_count_must_match(self):
        with self.assertRaisesRegex(rp.RunError, "asked for 2 threads"):
            rp.parse_powdem_json(json.dumps(self.GOOD), 2, "fixture")

    def test_not_json(self):
        with self.assertRaisesRegex(rp.RunError, "not valid JSON"):
            rp.parse_powdem_json("us_per_particle_step: 1", 1, "fixture")


class Protocol(unittest.TestCase):
    def test_070_is_the_baseline_protocol(self):
        self.assertEqual(rp.compression_plan(0.70, 1.0), {"D2": "0.7000", "n1": "30000",
                                                          "n2": "70000"})

    def test_090_adds_a_stage_at_the_same_log_strain_rate(self):
        plan = rp.compression_plan(0.90, 1.0)
        self.assertEqual(plan["D2"], "0.7000")
        # ln(0.9/0.7) / ln(0.7/0.6) * 70000 = 114122.0 steps
        self.assertEqual(plan["n3"], "114122")

    def test_quick_is_ten_times_faster(self):
        self.assertEqual(rp.compression_plan(0.70, 0.1)["n2"], "7000")


class Summary(unittest.TestCase):
    def test_ratio_of_medians_and_per_repetition_range(self):
        runs = []
        for rep, (lmp, pd) in enumerate([(0.27, 0.09), (0.30, 0.08), (0.25, 0.10)], 1):
            for code, us in (("lammps", lmp), ("powdem", pd)):
                runs.append({"code": code, "N": 4000, "D": 0.70, "ranks": 1, "rep": rep,
                             "us_per_particle_step": us, "ns_per_contact_step": us * 263,
                             "Z": 7.6, "P": 2.8e8})
        rows, ratios = rp.summarise(runs, [(4000, 0.70, 1)], ["lammps", "powdem"])
        self.assertEqual([r["us_median"] for r in rows], [0.27, 0.09])
        self.assertEqual(len(ratios), 1)
        self.assertAlmostEqual(ratios[0]["ratio"], 0.09 / 0.27)
        self.assertAlmostEqual(ratios[0]["rep_min"], 0.08 / 0.30)
        self.assertAlmostEqual(ratios[0]["rep_max"], 0.10 / 0.25)


class Command(unittest.TestCase):
    def run_script(self, *args, path=None):
        env = dict(os.environ)
        if path is not None:
            env["PATH"] = path
        return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True,
                              text=True, env=env, timeout=120)

    def test_help(self):
        r = self.run_script("--help")
        self.assertEqual(r.returncode, 0)
        self.assertIn("--powdem-bench", r.stdout)

    def test_bad_density_is_a_usage_error(self):
        r = self.run_script("--densities", "0.5")
        self.assertEqual(r.returncode, 2)
        self.assertIn("(0.60, 1.0)", r.stderr)

    def test_no_peers_is_skipped_not_failed_unless_required(self):
        with tempfile.TemporaryDirectory() as empty:
            r = self.run_script("--quick", "--no-install", "--out", empty, path=empty)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            self.assertIn("peers skipped", r.stdout)
            r = self.run_script("--quick", "--no-install", "--require", "--out", empty,
                                path=empty)
            self.assertEqual(r.returncode, 2, r.stdout + r.stderr)

    def test_dry_run_lists_interleaved_commands(self):
        with tempfile.TemporaryDirectory() as out:
            r = self.run_script("--quick", "--dry-run", "--ranks", "1", "--repetitions", "2",
                                "--powdem-bench", str(FAKE), "--out", out)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            runs = [line.split()[1] for line in r.stdout.splitlines()
                    if line.startswith("  run ")]
            self.assertEqual(len(runs), 6)              # 3 codes x 2 repetitions
            self.assertNotEqual(runs[0], runs[3])       # the first code rotates
            self.assertIn("--threads 1 --steps 2000 --warmup 200", r.stdout)

    def test_missing_powdem_reports_the_peers_alone(self):
        with tempfile.TemporaryDirectory() as out:
            r = self.run_script("--quick", "--dry-run", "--powdem-bench", out + "/absent",
                                "--out", out)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            self.assertIn("is missing", r.stdout)
            self.assertNotIn("--particles", r.stdout)


if __name__ == "__main__":
    unittest.main()
