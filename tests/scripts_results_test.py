#!/usr/bin/python3
"""Tests of scripts/octgi_results.py: intervals, Pareto fronts, time to error, bootstrap and the
'not resolved' verdict, on data with known answers. Run by CTest."""
import contextlib
import io
import math
import os
import subprocess
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts"))
import octgi_results as R  # noqa: E402


class PhotonPhase(unittest.TestCase):
    """Figure 1's photon phase: all of it, and the paper's way, with voxelizing timed apart."""

    def test_paper_phase_leaves_out_only_the_voxelization(self):
        octree = {"trace_s": "0.3", "build_s": "0.4", "detail": "voxelize_s=0.1;splat_s=0.28"}
        kd = {"trace_s": "0.3", "build_s": "2.0", "detail": "balance_s=0.4;precompute_s=1.5"}
        self.assertAlmostEqual(R.photon_phase(octree), 0.7)
        self.assertAlmostEqual(R.photon_phase_paper(octree), 0.6)
        self.assertAlmostEqual(R.photon_phase(kd), 2.3)
        self.assertAlmostEqual(R.photon_phase_paper(kd), 2.3)  # nothing of the kd-tree's is set apart


class IncompleteSweeps(unittest.TestCase):
    """A folder with runs.incomplete (a killed or failed sweep) is never read as a result."""

    def folder(self, marked):
        d = tempfile.mkdtemp(prefix="octgi_incomplete_")
        with open(os.path.join(d, "runs.csv"), "w") as f:
            f.write("run_index,repeat,quick,relmse\n0,0,0,0.5\n1,0,1,0.4\n")
        if marked:
            with open(os.path.join(d, "runs.incomplete"), "w") as f:
                f.write("status = failed\nruns_written = 1\nruns_planned = 4\n")
        return d

    def test_finished_folder_reads_without_its_quick_rows(self):
        rows = R.read_rows(os.path.join(self.folder(False), "runs.csv"))
        self.assertEqual([r["run_index"] for r in rows], ["0"])

    def test_marked_folder_reads_as_missing_with_a_warning(self):
        d = self.folder(True)
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            self.assertIsNone(R.read_rows(os.path.join(d, "runs.csv")))
            self.assertEqual(len(R.read_rows(os.path.join(d, "runs.csv"), allow_incomplete=True)), 1)
        self.assertIn("incomplete sweep (failed, 1 of 4 runs written", err.getvalue())

    def test_merge_results_refuses_an_unfinished_shard(self):
        good, bad = self.folder(False), self.folder(True)
        out = os.path.join(good, "merged.csv")
        script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts", "merge_results")
        r = subprocess.run(["/usr/bin/python3", script, out, os.path.join(good, "runs.csv"), os.path.join(bad, "runs.csv")],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 1)
        self.assertIn("its sweep did not finish", r.stderr)
        self.assertFalse(os.path.exists(out))


class VariantsTable(unittest.TestCase):
    """TABLES.md's octree variants against kd_knn: per scene, band and interior, each verdict from
    that scene's own kd_knn row; an unresolved overlap is '<=' or 'worse' by the means alone."""

    def test_verdicts_per_scene_and_bin(self):
        import tables as T
        root = tempfile.mkdtemp(prefix="octgi_variants_")
        head = "store,params,bin,seeds,commit,relmse,relmse_ci95\n"
        files = {
            os.path.join(root, "octree_variants_error", "store_error.csv"):
                "kd_knn,k=50,r0_1,8,c1,0.10,0.01\nkd_knn,k=50,r3_,8,c1,0.04,0.001\n"
                "octree_splat,depth=9,r0_1,8,c1,0.50,0.05\noctree_splat,depth=9,r3_,8,c1,0.039,0.002\n",
            os.path.join(root, "octree_variants_error", "two_rooms", "store_error.csv"):
                "kd_knn,k=50,r0_1,8,c2,0.70,0.50\nkd_knn,k=50,r3_,8,c2,0.17,0.02\n"
                "octree_splat,depth=9,r0_1,8,c2,0.15,0.07\noctree_splat,depth=9,r3_,8,c2,0.033,0.001\n",
        }
        for path, body in files.items():
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(path, "w") as fh:
                fh.write(head + body)
        saved = T.RES
        try:
            T.RES = root
            lines = [l for l in T.variants_table() if l.startswith("| ") and "octree_splat" in l]
        finally:
            T.RES = saved
        self.assertEqual(len(lines), 2)
        cornell, two_rooms = (l.split(" | ") for l in lines)
        self.assertEqual(cornell[0], "| cornell_bunnies")
        self.assertEqual(cornell[5], "band worse (resolved), interior <=")  # 0.039 vs 0.04, intervals overlap
        self.assertEqual(two_rooms[0], "| two_rooms")
        self.assertEqual(two_rooms[5], "band <=, interior <= (resolved)")  # its own kd_knn row, not cornell's
        self.assertEqual(two_rooms[6], "c2 |")


class QuerySpeedup(unittest.TestCase):
    def test_per_round_speedup_inverts_the_ratio_and_its_spread(self):
        import tables as T
        row = {"ratio_to": "kd_precomputed/own", "rounds": "9", "single_vs_ratio_to": "0.0625",
               "single_vs_ratio_to_min": "0.05", "single_vs_ratio_to_max": "0.1"}
        self.assertEqual(T.per_round_speedup(row, "ns_per_query_single"), "; per round 16.0x (10.0-20.0, 9 rounds)")
        # No batched spread columns, another reference row, or the mixed column: nothing to add.
        self.assertEqual(T.per_round_speedup(row, "ns_per_query_batched"), "")
        self.assertEqual(T.per_round_speedup(dict(row, ratio_to="kd_knn/own"), "ns_per_query_single"), "")
        self.assertEqual(T.per_round_speedup(row, "ns_per_query"), "")

    def test_a_time_longer_than_the_papers_reads_slower_not_a_fraction_faster(self):
        import tables as T
        self.assertEqual(T.faster_or_slower(3.5, 0.158), "22.2x faster")
        self.assertEqual(T.faster_or_slower(3.5, 3.912), "1.1x slower")
        self.assertEqual(T.faster_or_slower(3.5, 3.5), "1.0x faster")

    def test_against_floor_divides_by_the_floor_row_and_picks_the_fastest_batched_octree(self):
        import tables as T
        row = lambda store, engine, single, batched: {"store": store, "engine": engine, "ns_per_query_single": str(single),
                                                      "ns_per_query_batched": str(batched)}
        bench = [row("kd_precomputed", "own", 900, 1000), row("octree_splat", "depth9", 200, 60),
                 row("octree_splat", "depth9_packed", 54, 25), row("memory_floor", "random_line", 27, 20)]
        ours, ratio = T.against_floor(bench)
        self.assertEqual(ours, "floor 27 / 20 ns; octree_splat depth9_packed 54 / 25 ns; kd_precomputed 900 / 1000 ns")
        self.assertEqual(ratio, "octree_splat depth9_packed 2.0x / 1.2x; kd_precomputed 33.3x / 50.0x the floor")
        self.assertIsNone(T.against_floor(bench[:3]))  # rows from before --floor


class GenericPlot(unittest.TestCase):
    """scripts/plot.py on a folder it has never seen: expressions over columns and detail keys."""
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts", "plot.py")

    def folder(self):
        d = tempfile.mkdtemp(prefix="octgi_plot_")
        with open(os.path.join(d, "runs.csv"), "w") as f:
            f.write("store,seed,quick,x,render_s,build_s,detail\n"
                    "a,1,0,1,2.0,1.0,splat_s=0.5\na,2,0,1,4.0,1.0,splat_s=0.5\nb,1,0,2,1.0,0.5,splat_s=0.25\n")
        return d

    def run_plot(self, *args):
        return subprocess.run(["/usr/bin/python3", self.script, *args], capture_output=True, text=True)

    def test_expressions_of_columns_and_detail_keys(self):
        sys.path.insert(0, os.path.dirname(self.script))
        import plot  # noqa: E402
        row = {"render_s": "2.0", "build_s": "1.0", "relmse": "", "detail": "splat_s=0.5;voxels=10"}
        self.assertEqual(plot.evaluate("render_s+build_s", row), 3.0)
        self.assertEqual(plot.evaluate("1e3*voxels/splat_s", row), 20000.0)
        self.assertIsNone(plot.evaluate("relmse", row))  # empty cell: no point, not 0
        self.assertIsNone(plot.evaluate("render_s/(build_s-1)", row))

    def test_writes_a_png_for_an_unseen_folder(self):
        d = self.folder()
        out = os.path.join(d, "p.png")
        r = self.run_plot(d, "--x", "x", "--y", "render_s+build_s", "--hue", "store", "--pareto", "--out", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertTrue(os.path.getsize(out) > 1000)

    def test_refuses_unknown_columns_code_and_unfinished_folders(self):
        d = self.folder()
        out = os.path.join(d, "p.png")
        r = self.run_plot(d, "--x", "nosuch", "--y", "render_s", "--out", out)
        self.assertEqual(r.returncode, 2)
        self.assertIn("no column or detail key nosuch", r.stderr)
        r = self.run_plot(d, "--x", "x", "--y", "__import__('os')", "--out", out)
        self.assertEqual(r.returncode, 2)
        open(os.path.join(d, "runs.incomplete"), "w").write("status = running\n")
        r = self.run_plot(d, "--x", "x", "--y", "render_s", "--out", out)
        self.assertEqual(r.returncode, 2)
        self.assertFalse(os.path.exists(out))


class Intervals(unittest.TestCase):
    def test_mean_ci_matches_the_t_interval(self):
        mean, half = R.mean_ci([1.0, 2.0, 3.0, 4.0])
        self.assertAlmostEqual(mean, 2.5)
        self.assertAlmostEqual(half, 3.182 * math.sqrt((2.25 + 0.25 + 0.25 + 2.25) / 3 / 4), places=6)

    def test_one_seed_has_no_finite_interval(self):
        self.assertEqual(R.mean_ci([0.3])[1], float("inf"))


class Fronts(unittest.TestCase):
    def test_pareto_front_drops_dominated_points(self):
        pts = [(1, 0.5), (2, 0.6), (3, 0.2), (4, 0.3), (5, 0.1)]
        self.assertEqual(R.pareto_front(pts), [(1, 0.5), (3, 0.2), (5, 0.1)])

    def test_time_to_error_interpolates_log_log(self):
        front = [(1.0, 0.4), (4.0, 0.1)]
        # log-linear between (1, 0.4) and (4, 0.1): error 0.2 is halfway in log error -> t = 2.
        self.assertAlmostEqual(R.time_to_error(front, 0.2), 2.0)
        self.assertEqual(R.time_to_error(front, 0.5), 1.0)
        self.assertIsNone(R.time_to_error(front, 0.05))

    def test_threshold_is_not_decided_by_the_worst_stores_best(self):
        # A store whose best point misses the target by 0.2% does not reach it: None, not a time.
        self.assertIsNone(R.time_to_error([(1.0, 0.0166), (2.0, 0.016576)], 0.0165506))


class Bootstrap(unittest.TestCase):
    def configs(self, scale, spread):
        # error = 1 / time, two configurations, four seeds each with a known spread in time
        return {("a",): [(1.0 * scale + d, 1.0) for d in spread], ("b",): [(4.0 * scale + d, 0.25) for d in spread]}

    def test_interval_contains_the_estimate_and_is_reproducible(self):
        c = self.configs(1.0, [-0.1, 0.0, 0.05, 0.1])
        est, lo, hi, share = R.bootstrap_time_to_error(c, 0.5)
        self.assertEqual(share, 1.0)
        self.assertLessEqual(lo, est)
        self.assertLessEqual(est, hi)
        self.assertEqual((est, lo, hi), R.bootstrap_time_to_error(c, 0.5)[:3])

    def test_verdicts(self):
        fast = R.bootstrap_time_to_error(self.configs(1.0, [-0.1, 0.0, 0.05, 0.1]), 0.5)
        slow = R.bootstrap_time_to_error(self.configs(3.0, [-0.1, 0.0, 0.05, 0.1]), 0.5)
        near = R.bootstrap_time_to_error(self.configs(1.02, [-0.1, 0.0, 0.05, 0.1]), 0.5)
        self.assertEqual(R.compare_intervals(fast[1:3], slow[1:3]), "a faster")
        self.assertEqual(R.compare_intervals(slow[1:3], fast[1:3]), "b faster")
        self.assertEqual(R.compare_intervals(fast[1:3], near[1:3]), "not resolved")

    def test_target_reached_by_too_few_resamples_has_no_interval(self):
        c = {("a",): [(1.0, 0.09), (1.0, 0.2), (1.0, 0.2), (1.0, 0.2)]}
        est, lo, hi, share = R.bootstrap_time_to_error(c, 0.1)
        self.assertIsNone(lo)
        self.assertLess(share, 0.95)


if __name__ == "__main__":
    unittest.main()
