"""`mpirun -np N granflow run`: one rank is the plain run bit for bit; DEM on 2, 3 and 4 ranks
gives its positions to round-off over the first 100 steps (compared by id after the gather) and
its measures within the chaos band; a run stopped on 2 ranks continues on 3; bricks across a
periodic axis and bricks that hold no particle work; the set-up reads each rank's share of the
packing cache (packed by bricks where it must be, or on rank 0 with --pack-whole); frames by
pieces hold the gathered frames;
SPH on any number of ranks and threads,
restarts included, is the plain run bit for bit; the studies refuse several ranks with one clear
message (docs/parallel.md)."""
import glob
import json
import os
import shutil
import signal
import subprocess
import time
import unittest
import xml.etree.ElementTree as ET

import numpy as np

from support import BINARY, case_file, fresh_dir, read_bytes, set_args
from granflow.report import read_vtp

MPIRUN = shutil.which("mpirun")
# A 2-core machine run as root, in a container: what Open MPI needs to start there.
ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_btl_vader_single_copy_mechanism="none", OMPI_MCA_rmaps_base_oversubscribe="1")

# 100 steps of Δt = 4e-5 s (2D) or 2e-5 s (3D slab), one frame at the end.
COLUMN_2D = {"dem.diameter_scale": 3, "dem.time_step": 4e-5, "case.end_time": 0.004,
             "output.interval": 0.004}
DRUM_2D = dict(COLUMN_2D)
SLAB_3D = {"case.dimension": 3, "dem.slab_thickness": 0.025, "dem.diameter_scale": 3,
           "dem.time_step": 2e-5, "case.end_time": 0.002, "output.interval": 0.002}
RODS_2D = {"dem.diameter_scale": 3, "case.end_time": 0.00125, "output.interval": 0.00125}
RODS_3D = dict(RODS_2D, **{"column.width": 0.1, "column.height": 0.05, "column.floor_length": 0.3})
# Positions after 100 steps: the sums of contact forces run in another order on several ranks,
# so they differ by round-off, which the contacts amplify (measured: below 1e-16 m in these
# cases; 1e-12 m is a thousandth of a micrometre against millimetre grains). Shaped grains: each
# contact's Newton solve stops at its tolerance, so a round-off change of its warm start moves
# its answer within that tolerance (measured: 1e-13 m after 320 steps); 1e-9 m for them.
POSITION_TOLERANCE_M = 1e-12
SHAPED_POSITION_TOLERANCE_M = 1e-9
# SPH: the ranks share the chunks of the pair loops and add every row's sums in the plain run's
# order, so the files are the plain run's, byte for byte. The collapse at 32 particles across
# (512 particles, 5 chunks of rows) for 0.02 s (708 steps, the density filter every 20 steps);
# the drum of 566 particles for 0.01 s (547 steps; its rotating wall rebuilds the list often).
SPH_COLUMN = {"sph.particles_across_width": 32, "case.end_time": 0.02, "output.interval": 0.01}
SPH_DRUM = {"sph.drum_particles": 600, "case.end_time": 0.01, "output.interval": 0.005}
SPH_SAME_FILES = ("checkpoint.bin", "measures.csv", "surface.csv", "case.toml")


def mpi_run(ranks, case, overrides, out, *extra, cache=None):
    """`cache`: the packing cache folder (else the tests' shared one)."""
    threads = [] if "--threads" in extra else ["--threads", "1"]
    cmd = [MPIRUN, "--oversubscribe", "-np", str(ranks), BINARY, "run", case_file(case),
           "--out", out, "--quiet"] + threads + set_args(overrides) + list(extra)
    env = ENV if cache is None else dict(ENV, GRANFLOW_CACHE_DIR=cache)
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    return r.returncode, r.stdout + r.stderr


def plain_run(case, overrides, out, *extra, cache=None):
    cmd = [BINARY, "run", case_file(case), "--out", out, "--quiet", "--threads", "1"] + \
        set_args(overrides) + list(extra)
    env = None if cache is None else dict(os.environ, GRANFLOW_CACHE_DIR=cache)
    r = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    return r.returncode, r.stdout + r.stderr


def read_table(path):
    """A CSV table's numbers, without its # lines and its header."""
    with open(path) as f:
        rows = [line for line in f if not line.startswith("#")][1:]
    return np.array([[float(v) for v in row.split(",")] for row in rows])


def derived_note(out, name):
    """The note of a derived quantity in summary.json (e.g. whether the bed was packed now)."""
    return next(q["note"] for q in summary(out)["derived_quantities"] if q["name"] == name)


def packing_file(cache):
    """The one packing in a cache folder, as bytes, without the wall time of its packing (the
    last of the nine numbers of its report, after the key)."""
    files = glob.glob(os.path.join(cache, "dem_packing_*.bin"))
    assert len(files) == 1, files
    data = read_bytes(files[0])
    seconds = 8 + int.from_bytes(data[:8], "little") + 8 * 8
    return data[:seconds] + data[seconds + 8:]


def physics_diagnostics(s):
    """A summary's diagnostics without the distributed run's own (mpi_*)."""
    return {k: v for k, v in s["diagnostics"].items() if not k.startswith("mpi_")}


def last_positions(out):
    """The last frame's positions, in id order."""
    frame = read_vtp(sorted(glob.glob(os.path.join(out, "frames", "particles_*.vtp")))[-1])
    order = np.argsort(frame["fields"]["id"][:, 0])
    return frame["points"][order]


def summary(out):
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def built_with_mpi():
    """Whether the binary was built with MPI (`granflow --version` says "MPI on")."""
    r = subprocess.run([BINARY, "--version"], capture_output=True, text=True, timeout=60)
    return "MPI on" in r.stdout


@unittest.skipIf(MPIRUN is None, "no mpirun (openmpi-bin)")
@unittest.skipUnless(built_with_mpi(), "granflow built without MPI (-DGRANFLOW_MPI=OFF)")
class Mpi(unittest.TestCase):
    def test_one_rank_is_the_plain_run_bit_for_bit(self):
        d = fresh_dir("mpi_one_rank")
        plain, one = os.path.join(d, "plain"), os.path.join(d, "one")
        self.assertEqual(plain_run("column_collapse_dem.toml", COLUMN_2D, plain)[0], 0)
        code, text = mpi_run(1, "column_collapse_dem.toml", COLUMN_2D, one)
        self.assertEqual(code, 0, text)
        for f in ["checkpoint.bin", "measures.csv", "surface.csv", "frames/particles_000001.vtp"]:
            self.assertEqual(read_bytes(os.path.join(plain, f)), read_bytes(os.path.join(one, f)), f)
        self.assertEqual(summary(plain)["measures"], summary(one)["measures"])

    def check_ranks_agree(self, case, overrides, name, tolerance=POSITION_TOLERANCE_M,
                          ranks_and_args=((1,), (2,), (3,), (4,))):
        d = fresh_dir("mpi_" + name)
        ref = None
        for ranks, *extra in ranks_and_args:
            out = os.path.join(d, "np%d" % ranks)
            code, text = mpi_run(ranks, case, overrides, out, *extra)
            self.assertEqual(code, 0, text)
            x = last_positions(out)
            s = summary(out)
            self.assertEqual(s["mpi_ranks"], ranks)
            if ref is None:
                ref = x
                continue
            self.assertEqual(x.shape, ref.shape, "np = %d lost or gained particles" % ranks)
            self.assertLess(np.abs(x - ref).max(), tolerance, "np = %d" % ranks)
            self.assertGreater(s["diagnostics"]["mpi_ghosts"], 0)
            self.assertGreaterEqual(s["diagnostics"]["mpi_force_imbalance"], 1.0 - 1e-12)
        return s

    def test_2d_column_on_2_3_4_ranks_agrees_with_one(self):
        self.check_ranks_agree("column_collapse_dem.toml", COLUMN_2D, "column")

    def test_3d_slab_on_2_3_4_ranks_agrees_with_one(self):
        self.check_ranks_agree("column_collapse_dem.toml", SLAB_3D, "slab")

    def test_a_rank_holds_arrays_of_its_share_only(self):
        # memory_bytes_per_particle: the largest rank's particle and list arrays (capacity,
        # ghosts included) per owned particle, at the end. Arrays grown by doubling as ghosts
        # are appended and particles arrive keep up to their size again unused: 1215 B here;
        # reserved exactly, 1027 B (the ghosts are 2 % of the particles).
        d = fresh_dir("mpi_share")
        code, text = mpi_run(2, "column_collapse_dem.toml", SLAB_3D, d)
        self.assertEqual(code, 0, text)
        self.assertLess(summary(d)["diagnostics"]["memory_bytes_per_particle"], 1100)

    def test_set_up_by_bricks_packs_whole_on_rank_0_then_each_rank_reads_its_share(self):
        # With --pack-whole a missing or damaged packing is made on rank 0 alone, the plain run's
        # packing (same thread count), and written to the cache; then every rank reads all
        # positions and radii for the cuts, and of the other arrays only its brick's particles
        # (mpi_setup_particles: the most that a rank held whole; measured 6629 of 13 255 on 2
        # ranks for the full slab). The runs give one rank's positions after 100 steps.
        d = fresh_dir("mpi_setup_bricks")
        plain, plain_cache, cache = (os.path.join(d, n) for n in ("plain", "cache_plain", "cache"))
        code, text = plain_run("column_collapse_dem.toml", SLAB_3D, plain, cache=plain_cache)
        self.assertEqual(code, 0, text)
        self.assertEqual(derived_note(plain, "particles"), "packed now")
        ref, n = last_positions(plain), summary(plain)["particles"]
        for ranks, step in ((2, "packs"), (3, "reads"), (2, "repacks")):
            label = "np = %d %s" % (ranks, step)
            if step == "repacks":  # a cache file cut short is packed again, not read
                path = glob.glob(os.path.join(cache, "dem_packing_*.bin"))[0]
                with open(path, "r+b") as f:
                    f.truncate(os.path.getsize(path) // 2)
            out = os.path.join(d, "np%d_%s" % (ranks, step))
            code, text = mpi_run(ranks, "column_collapse_dem.toml", SLAB_3D, out, "--pack-whole",
                                 cache=cache)
            self.assertEqual(code, 0, text)
            self.assertEqual(derived_note(out, "particles"),
                             "packing read from the cache" if step == "reads" else "packed now", label)
            self.assertEqual(packing_file(cache), packing_file(plain_cache), label)
            x = last_positions(out)
            self.assertEqual(x.shape, ref.shape, label)
            self.assertLess(np.abs(x - ref).max(), POSITION_TOLERANCE_M, label)
            s = summary(out)
            self.assertEqual(s["particles"], n, label)
            # The cuts even out the count: a rank's share is about n / ranks.
            held = s["diagnostics"]["mpi_setup_particles"]
            self.assertGreater(held, 0, label)
            self.assertLess(held, 1.1 * n / ranks, label)

    def check_packed_by_bricks(self, case, overrides, name, ranks):
        """A new packing made by bricks on `ranks` ranks against the plain run's packing of the
        same case; then a plain run and a run on another rank count read it from the cache and
        start from the same bed. Returns the summaries (plain, by bricks)."""
        d = fresh_dir("mpi_pack_" + name)
        plain, plain_cache, cache = (os.path.join(d, n) for n in ("plain", "cache_plain", "cache"))
        code, text = plain_run(case, overrides, plain, cache=plain_cache)
        self.assertEqual(code, 0, text)
        bricks = os.path.join(d, "bricks")
        code, text = mpi_run(ranks, case, overrides, bricks, cache=cache)
        self.assertEqual(code, 0, text)
        self.assertEqual(derived_note(bricks, "particles"), "packed now")
        self.assertIn("packed by bricks on %d ranks" % ranks, derived_note(bricks, "packing_particles"))
        ref = last_positions(bricks)
        for label, run in (("plain", lambda out: plain_run(case, overrides, out, cache=cache)),
                           ("np %d" % (ranks + 1),
                            lambda out: mpi_run(ranks + 1, case, overrides, out, cache=cache))):
            out = os.path.join(d, "reads_" + label.replace(" ", ""))
            code, text = run(out)
            self.assertEqual(code, 0, text)
            self.assertEqual(derived_note(out, "particles"), "packing read from the cache", label)
            x = last_positions(out)
            self.assertEqual(x.shape, ref.shape, label)
            self.assertLess(np.abs(x - ref).max(), POSITION_TOLERANCE_M, label)
        return summary(plain), summary(bricks)

    def test_a_new_packing_is_made_by_bricks_and_any_run_reads_it(self):
        # Without --pack-whole the ranks pack a new bed by bricks, each settling, compressing
        # and relaxing its brick's grains, with the packing's decisions (at rest, the lid's
        # force, the heights, the trim level) reduced over the ranks. Its sums run in another
        # order than the plain packing's and the settling is chaotic, so the bed is another
        # one of the same packing: the same trim rule (the mean height between the target and
        # half a small grain above it), the particle count within 2 % and the solid fraction
        # within 0.01 of the plain packing's (measured on the coarse slab: 3215 against 3208
        # grains, 0.5582 against 0.5577).
        plain, bricks = self.check_packed_by_bricks("column_collapse_dem.toml", SLAB_3D, "slab", 2)
        derived = [{q["name"]: q["value"] for q in s["derived_quantities"]} for s in (plain, bricks)]
        height, d_min = 0.1, derived[0]["smallest_diameter"]
        for q in derived:
            self.assertGreaterEqual(q["packing_height"], height)
            self.assertLessEqual(q["packing_height"], height + 0.5 * d_min)
        self.assertLess(abs(bricks["particles"] / plain["particles"] - 1.0), 0.02)
        self.assertLess(abs(derived[1]["packing_fraction"] - derived[0]["packing_fraction"]), 0.01)
        self.assertGreater(derived[1]["packing_contact_number"], 3.0)  # a bed, not a gas
        # No rank holds the bed whole at set-up, packing included.
        self.assertLess(bricks["diagnostics"]["mpi_setup_particles"], 1.1 * bricks["particles"] / 2)

    def test_a_drum_packed_by_bricks_with_the_lid_fills_to_its_level(self):
        # The drum's shelf insertion, the lid of the paper's procedure and the trim at the fill
        # level, on 3 ranks: the bed's solid fraction over the segment below the fill level is
        # that of a settled bed of disks (above 0.75; measured 0.833) and within 0.02 of the
        # plain packing's.
        paper = dict(DRUM_2D, **{"dem.packing.procedure": "paper"})
        plain, bricks = self.check_packed_by_bricks("drum_dem.toml", paper, "drum", 3)
        fractions = [next(q["value"] for q in s["derived_quantities"]
                          if q["name"] == "packing_fraction") for s in (plain, bricks)]
        for f in fractions:
            self.assertGreater(f, 0.75)
        self.assertLess(abs(fractions[1] - fractions[0]), 0.02)

    def test_a_packing_that_fails_on_the_ranks_stops_them_with_one_message(self):
        d = fresh_dir("mpi_pack_fails")
        code, text = mpi_run(2, "column_collapse_dem.toml",
                             dict(COLUMN_2D, **{"dem.packing.compress": True,
                                                "dem.packing.compress_pressure": 1e9,
                                                "dem.packing.compress_speed": 1}),
                             os.path.join(d, "run"), cache=os.path.join(d, "cache"))
        self.assertEqual(code, 1, text)
        self.assertEqual(text.count("the packing lid reached the floor"), 1, text)
        self.assertFalse(glob.glob(os.path.join(d, "cache", "dem_packing_*.bin")))

    def test_frames_by_pieces_hold_the_gathered_frames(self):
        # output.pieces: each rank writes its own particles of a frame and rank 0 the .pvtp that
        # lists the pieces, which particles.pvd names; the measures, which combine the ranks'
        # pieces by reductions (no rank gathers the frame), are the gathered frames'. Without
        # ranks (a plain run) the key changes nothing: the one .vtp.
        d = fresh_dir("mpi_pieces")
        case = dict(SLAB_3D, **{"output.interval": 0.001})
        whole, pieces, plain = (os.path.join(d, n) for n in ("whole", "pieces", "plain"))
        for out, extra in ((whole, ()), (pieces, ("--set", "output.pieces=true"))):
            code, text = mpi_run(3, "column_collapse_dem.toml", case, out, *extra)
            self.assertEqual(code, 0, text)
        code, text = plain_run("column_collapse_dem.toml", case, plain, "--set",
                               "output.pieces=true")
        self.assertEqual(code, 0, text)
        self.assertTrue(os.path.exists(os.path.join(plain, "frames", "particles_000002.vtp")))
        self.assert_same_measures(whole, pieces)
        self.assertEqual(glob.glob(os.path.join(pieces, "frames", "particles_*.vtp")), [])
        root = ET.parse(os.path.join(pieces, "particles.pvd")).getroot()
        listed = [ds.get("file") for ds in root.iter("DataSet") if ds.get("part") == "0"]
        self.assertEqual(listed, ["frames/particles_%06d.pvtp" % k for k in range(3)])
        for k, name in enumerate(listed):
            path = os.path.join(pieces, name)
            sources = [p.get("Source") for p in ET.parse(path).getroot().iter("Piece")]
            self.assertEqual(sources, ["particles_%06d/piece_%d.vtp" % (k, r) for r in range(3)])
            for src in sources:  # every rank owns particles of the slab
                self.assertGreater(len(read_vtp(os.path.join(os.path.dirname(path), src))
                                       ["points"]), 0, src)
            a = read_vtp(os.path.join(whole, "frames", "particles_%06d.vtp" % k))
            b = read_vtp(path)
            oa, ob = np.argsort(a["fields"]["id"][:, 0]), np.argsort(b["fields"]["id"][:, 0])
            self.assertEqual(b["time"], a["time"])
            self.assertTrue(np.array_equal(a["points"][oa], b["points"][ob]), name)
            self.assertEqual(sorted(a["fields"]), sorted(b["fields"]))
            for f in a["fields"]:
                self.assertTrue(np.array_equal(a["fields"][f][oa], b["fields"][f][ob]), f)
        # The drum cut in four even slabs, whose upper ones hold no particle: their pieces are
        # empty files, and the .pvtp (rank 0's) declares every array of the frame.
        drum, drum_whole = os.path.join(d, "drum"), os.path.join(d, "drum_whole")
        for out, extra in ((drum_whole, ()), (drum, ("--set", "output.pieces=true"))):
            code, text = mpi_run(4, "drum_dem.toml", DRUM_2D, out, "--bricks", "1x4",
                                 "--no-balance", *extra)
            self.assertEqual(code, 0, text)
        self.assert_same_measures(drum_whole, drum)
        path = os.path.join(drum, "frames", "particles_000001.pvtp")
        sizes = [len(read_vtp(os.path.join(drum, "frames", "particles_000001",
                                           "piece_%d.vtp" % r))["points"]) for r in range(4)]
        self.assertIn(0, sizes)
        frame = read_vtp(path)
        ids = frame["fields"]["id"][:, 0]
        self.assertEqual(len(ids), summary(drum)["particles"])
        self.assertEqual(len(set(ids)), len(ids))  # each particle in one piece
        declared = [a.get("Name") for a in ET.parse(path).getroot().iter("PDataArray")]
        self.assertEqual(declared, ["velocity", "angular_velocity", "radius", "id", "extent",
                                    "Points"])
        empty = os.path.join(drum, "frames", "particles_000001", "piece_%d.vtp" % sizes.index(0))
        held = [a.get("Name") for a in ET.parse(empty).getroot().iter("DataArray")]
        self.assertEqual([n for n in held if n in declared], declared, empty)

    def assert_same_measures(self, whole, pieces):
        # The reductions add the grid's volume fractions, the speeds and the drum's sums in
        # another order: round-off, which the 9 digits written can show in their last one.
        tables = ["measures.csv", "surface.csv"]
        tables += [t for t in ("drum_surface_mean.csv", "drum_velocity_grid.csv")
                   if os.path.exists(os.path.join(whole, t))]
        for table in tables:
            a, b = (read_table(os.path.join(o, table)) for o in (whole, pieces))
            self.assertEqual(a.shape, b.shape, table)
            self.assertTrue(np.allclose(a, b, rtol=1e-8, atol=1e-12, equal_nan=True), table)
        a, b = summary(whole)["measures"], summary(pieces)["measures"]
        self.assertEqual(sorted(a), sorted(b))
        for k in a:
            if isinstance(a[k], str) or a[k] is None:
                self.assertEqual(a[k], b[k], k)
            else:
                self.assertTrue(np.isclose(a[k], b[k], rtol=1e-9, atol=1e-15), k)

    def test_drum_on_2_3_4_ranks_agrees_with_one(self):
        self.check_ranks_agree("drum_dem.toml", DRUM_2D, "drum")

    def test_ranks_with_two_threads_each_agree_with_one_rank(self):
        # OpenMP inside each rank (threads from 100 particles on, so that the coarse slab uses
        # them): the threaded half list sums in another order, which is round-off again.
        slab = dict(SLAB_3D, **{"dem.parallel_min_particles": 100})
        self.check_ranks_agree("column_collapse_dem.toml", slab, "hybrid",
                               ranks_and_args=((1,), (2, "--threads", "2")))

    def test_periodic_slab_cut_across_its_periodic_axis_agrees_with_one_rank(self):
        # Two bricks along z, the periodic axis: each holds the other's particles as ghosts,
        # reached across the periodic face as well as the inner one.
        slab = dict(SLAB_3D, **{"dem.periodic_z": True, "dem.slab_thickness": 0.04})
        self.check_ranks_agree("column_collapse_dem.toml", slab, "periodic",
                               ranks_and_args=((1,), (2, "--bricks", "1x1x2")))

    def test_ranks_that_hold_only_walls_agree_with_one_rank(self):
        # The drum cut in four slabs even over its box: the upper ones hold the wall and no
        # particle (the bed lies in the lower half).
        s = self.check_ranks_agree("drum_dem.toml", DRUM_2D, "empty",
                                   ranks_and_args=((1,), (4, "--bricks", "1x4", "--no-balance")))
        self.assertEqual(s["diagnostics"]["mpi_fewest_particles"], 0)
        # Shaped grains too: an empty rank takes part in the gathers of their half-widths and
        # areas.
        s = self.check_ranks_agree("drum_dem_rods_2d.toml", RODS_2D, "empty_rods",
                                   SHAPED_POSITION_TOLERANCE_M,
                                   ((1,), (4, "--bricks", "1x4", "--no-balance")))
        self.assertEqual(s["diagnostics"]["mpi_fewest_particles"], 0)

    def test_rod_column_on_2_3_4_ranks_agrees_with_one(self):
        self.check_ranks_agree("column_collapse_dem_rods_2d.toml", RODS_2D, "rods",
                               SHAPED_POSITION_TOLERANCE_M)

    def test_3d_rod_column_on_2_3_ranks_agrees_with_one(self):
        # The paper's superquadric rods in their 3D slab (quaternions, the midway-point solve).
        self.check_ranks_agree("column_collapse_dem_rods.toml", RODS_3D, "rods3d",
                               SHAPED_POSITION_TOLERANCE_M, ((1,), (2,), (3,)))

    def test_column_end_and_a_restart_on_other_ranks_stay_in_the_chaos_band(self):
        # 0.2 s of collapse: one rank straight; 2 ranks straight; 2 ranks stopped at 0.1 s and
        # continued on 3. Run-outs within ±1.5 cm (the band of the seed-to-seed spread).
        d = fresh_dir("mpi_restart")
        case = dict(COLUMN_2D, **{"case.end_time": 0.2, "output.interval": 0.05})
        one, two, moved = (os.path.join(d, n) for n in ("one", "two", "moved"))
        for ranks, out in ((1, one), (2, two)):
            code, text = mpi_run(ranks, "column_collapse_dem.toml", case, out)
            self.assertEqual(code, 0, text)
        code, text = mpi_run(2, "column_collapse_dem.toml", case, moved, "--stop-at", "0.1")
        self.assertEqual(code, 1, text)  # stopped as asked, with a checkpoint
        plain = os.path.join(d, "plain")  # the same checkpoint continued without MPI
        shutil.copytree(moved, plain)
        r = subprocess.run([BINARY, "run", "--restart", plain, "--quiet", "--threads", "1"],
                           capture_output=True, text=True, timeout=600)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        r = subprocess.run([MPIRUN, "--oversubscribe", "-np", "3", BINARY, "run", "--restart", moved,
                            "--quiet", "--threads", "1"],
                           capture_output=True, text=True, env=ENV, timeout=600)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        r1 = summary(one)["measures"]["runout_m"]
        for out in (two, moved, plain):
            s = summary(out)
            self.assertEqual(s["particles"], summary(one)["particles"])
            self.assertAlmostEqual(s["measures"]["runout_m"], r1, delta=0.015)
        self.assertEqual(summary(moved)["mpi_ranks"], 3)

    def test_drum_time_averages_by_reductions_continue_across_a_restart_on_other_ranks(self):
        # By pieces, every rank keeps the drum's per-frame samples (from the reductions) and
        # loads them from the checkpoint: 0.2 s straight on 2 ranks, and stopped at 0.1 s on 2
        # and continued on 3, average the same frames to the same angle (±0.5°: the flow after
        # the restart differs by round-off).
        d = fresh_dir("mpi_restart_drum")
        case = dict(DRUM_2D, **{"case.end_time": 0.2, "output.interval": 0.01,
                                "output.pieces": True})
        straight, moved = os.path.join(d, "straight"), os.path.join(d, "moved")
        code, text = mpi_run(2, "drum_dem.toml", case, straight)
        self.assertEqual(code, 0, text)
        code, text = mpi_run(2, "drum_dem.toml", case, moved, "--stop-at", "0.1")
        self.assertEqual(code, 1, text)  # stopped as asked, with a checkpoint
        r = subprocess.run([MPIRUN, "--oversubscribe", "-np", "3", BINARY, "run", "--restart", moved,
                            "--quiet", "--threads", "1"],
                           capture_output=True, text=True, env=ENV, timeout=600)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        a, b = summary(straight)["measures"], summary(moved)["measures"]
        self.assertGreater(a["averaged_frames"], 5)
        self.assertEqual(a["averaged_frames"], b["averaged_frames"])
        self.assertEqual(a["regime"], b["regime"])
        self.assertAlmostEqual(a["dynamic_angle_deg"], b["dynamic_angle_deg"], delta=0.5)
        self.assertEqual(read_table(os.path.join(straight, "measures.csv")).shape,
                         read_table(os.path.join(moved, "measures.csv")).shape)

    def assert_restarts_continue_the_straight_run(self, d, case, stop_ranks, stop_at, ranks,
                                                  check_straight=None):
        """The case straight without MPI, and stopped at `stop_at` on `stop_ranks` and continued
        on each of `ranks` (0: without MPI): the last positions within POSITION_TOLERANCE_M."""
        straight, part = os.path.join(d, "straight"), os.path.join(d, "part")
        code, text = plain_run("column_collapse_dem.toml", case, straight)
        self.assertEqual(code, 0, text)
        if check_straight:
            check_straight(straight)
        code, text = mpi_run(stop_ranks, "column_collapse_dem.toml", case, part, "--stop-at",
                             str(stop_at))
        self.assertEqual(code, 1, text)  # stopped as asked, with a checkpoint
        ref = last_positions(straight)
        for n in ranks:
            out = os.path.join(d, "np%d" % n)
            shutil.copytree(part, out)
            cmd = [BINARY, "run", "--restart", out, "--quiet", "--threads", "1"]
            if n:
                cmd = [MPIRUN, "--oversubscribe", "-np", str(n)] + cmd
            r = subprocess.run(cmd, capture_output=True, text=True, env=ENV, timeout=600)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            x = last_positions(out)
            self.assertEqual(x.shape, ref.shape)
            self.assertLess(np.abs(x - ref).max(), POSITION_TOLERANCE_M, "np = %d" % n)

    def test_a_restart_on_2_and_3_ranks_continues_the_plain_run_to_round_off(self):
        # Each rank reads only its brick's share of the checkpoint (DemSystem::load_state_share):
        # the continued run is the straight plain run's to round-off, on any number of ranks.
        case = dict(SLAB_3D, **{"case.end_time": 0.004, "output.interval": 0.001})
        self.assert_restarts_continue_the_straight_run(fresh_dir("mpi_restart_share"), case, 2,
                                                       0.002, (2, 3))

    def test_a_checkpoint_of_several_id_windows_restarts_to_the_straight_run(self):
        # Rank 0 writes the checkpoint a window of 4096 ids at a time (IdOrder): the paper's 2D
        # column (6659 disks of 6941 inserted, so two windows and missing ids) stopped on 3
        # ranks and continued on 2 and without MPI is the straight plain run to round-off.
        case = {"case.end_time": 0.002, "output.interval": 0.001}
        self.assert_restarts_continue_the_straight_run(
            fresh_dir("mpi_restart_windows"), case, 3, 0.001, (2, 0),
            lambda out: self.assertGreater(summary(out)["particles"], 4096))

    def test_a_damaged_or_foreign_checkpoint_stops_every_rank_with_one_message(self):
        # Rank 0 alone checks the checkpoint and reads it for all ranks (LockstepReading): a
        # byte changed or the file cut short is refused on every rank with one message, exit 1,
        # and so is a checkpoint written for another case.
        d = fresh_dir("mpi_damaged_checkpoint")
        part = os.path.join(d, "part")
        code, text = mpi_run(2, "column_collapse_dem.toml", COLUMN_2D, part, "--stop-at", "0.002")
        self.assertEqual(code, 1, text)  # stopped as asked, with a checkpoint
        for damage in ("flip", "cut"):
            out = os.path.join(d, damage)
            shutil.copytree(part, out)
            path = os.path.join(out, "checkpoint.bin")
            size = os.path.getsize(path)
            with open(path, "r+b") as f:
                if damage == "flip":
                    f.seek(size // 2)
                    byte = f.read(1)
                    f.seek(size // 2)
                    f.write(bytes([byte[0] ^ 0xFF]))
                else:
                    f.truncate(size // 2)
            cmd = [MPIRUN, "--oversubscribe", "-np", "3", BINARY, "run", "--restart", out,
                   "--quiet", "--threads", "1"]
            r = subprocess.run(cmd, capture_output=True, text=True, env=ENV, timeout=600)
            text = r.stdout + r.stderr
            self.assertEqual(r.returncode, 1, text)
            self.assertEqual(text.count("granflow: run failed:"), 1, text)
            self.assertIn("damaged or truncated", text)
        # So is a checkpoint of another case (its case.toml changed): the header's verdict.
        out = os.path.join(d, "other_case")
        shutil.copytree(part, out)
        toml = os.path.join(out, "case.toml")
        with open(toml) as f:
            text = f.read()
        self.assertIn("end_time = 0.004", text)
        with open(toml, "w") as f:
            f.write(text.replace("end_time = 0.004", "end_time = 0.005"))
        cmd = [MPIRUN, "--oversubscribe", "-np", "3", BINARY, "run", "--restart", out, "--quiet",
               "--threads", "1"]
        r = subprocess.run(cmd, capture_output=True, text=True, env=ENV, timeout=600)
        text = r.stdout + r.stderr
        self.assertEqual(r.returncode, 1, text)
        self.assertEqual(text.count("granflow: run failed:"), 1, text)
        self.assertIn("written for a different case", text)

    def test_a_blow_up_stops_every_rank_with_one_message(self):
        d = fresh_dir("mpi_blow_up")
        out = os.path.join(d, "run")
        code, text = mpi_run(2, "column_collapse_dem.toml",
                             dict(COLUMN_2D, **{"dem.time_step": 1e-3, "dem.accept_time_step": True,
                                                "case.end_time": 0.5}), out)
        self.assertEqual(code, 1, text)
        self.assertEqual(text.count("granflow: run failed:"), 1, text)
        self.assertIn("blew up", text)
        self.assertTrue(os.path.exists(os.path.join(out, "checkpoint.bin")))

    def test_sigterm_stops_every_rank_at_one_step_with_a_checkpoint(self):
        self.check_sigterm("column_collapse_dem.toml",
                           dict(COLUMN_2D, **{"case.end_time": 5.0, "output.interval": 0.01}),
                           "mpi_sigterm")

    def test_sph_sigterm_stops_every_rank_at_one_step_with_a_checkpoint(self):
        self.check_sigterm("column_collapse_sph.toml",
                           dict(SPH_COLUMN, **{"case.end_time": 5.0, "output.interval": 0.002}),
                           "mpi_sph_sigterm")

    def check_sigterm(self, case_name, case, name):
        d = fresh_dir(name)
        out = os.path.join(d, "run")
        cmd = [MPIRUN, "--oversubscribe", "-np", "2", BINARY, "run",
               case_file(case_name), "--out", out, "--quiet", "--threads",
               "1"] + set_args(case)
        p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                             env=ENV)
        frame = os.path.join(out, "frames", "particles_000002.vtp")
        for _ in range(600):  # until it steps (at most a minute)
            if os.path.exists(frame) or p.poll() is not None:
                break
            time.sleep(0.1)
        p.send_signal(signal.SIGTERM)
        text = p.communicate(timeout=120)[0]
        self.assertEqual(p.returncode, 1, text)
        self.assertEqual(text.count("granflow: interrupted"), 1, text)
        with open(os.path.join(out, "log.txt")) as f:
            self.assertIn("interrupted at", f.read())
        self.assertTrue(os.path.exists(os.path.join(out, "checkpoint.bin")))

    def test_a_sweep_runs_each_case_on_several_ranks(self):
        d = fresh_dir("mpi_sweep")
        out = os.path.join(d, "sweep")
        r = subprocess.run([BINARY, "sweep", case_file("column_collapse_dem.toml"), "--vary",
                            "dem.friction=0.3,0.4", "--ranks-per-run", "2", "--threads", "1",
                            "--out", out] + set_args(COLUMN_2D),
                           capture_output=True, text=True, env=ENV, timeout=600)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        runs = sorted(glob.glob(os.path.join(out, "*", "summary.json")))
        self.assertEqual(len(runs), 2, r.stdout + r.stderr)
        for path in runs:
            with open(path) as f:
                self.assertEqual(json.load(f)["mpi_ranks"], 2, path)

    def assert_same_sph_run(self, ref, out, label):
        frames = sorted(os.listdir(os.path.join(ref, "frames")))
        self.assertGreaterEqual(len(frames), 3)
        self.assertEqual(frames, sorted(os.listdir(os.path.join(out, "frames"))), label)
        for f in list(SPH_SAME_FILES) + ["frames/" + f for f in frames]:
            self.assertEqual(read_bytes(os.path.join(ref, f)), read_bytes(os.path.join(out, f)),
                             "%s: %s" % (label, f))
        a, b = summary(ref), summary(out)
        for key in ("particles", "steps", "end_time_s", "measures"):
            self.assertEqual(a[key], b[key], "%s: %s" % (label, key))
        self.assertEqual(physics_diagnostics(a), physics_diagnostics(b), label)

    def check_sph_runs(self, case, overrides, name, runs):
        """The plain run, then each (ranks, extra arguments...) of `runs` through mpirun: the same
        files byte for byte. Returns the last run's summary."""
        d = fresh_dir("mpi_sph_" + name)
        plain = os.path.join(d, "plain")
        code, text = plain_run(case, overrides, plain)
        self.assertEqual(code, 0, text)
        for ranks, *extra in runs:
            out = os.path.join(d, "np%d_%s" % (ranks, "_".join(extra).replace("-", "")))
            code, text = mpi_run(ranks, case, overrides, out, *extra)
            self.assertEqual(code, 0, text)
            label = "np = %d %s" % (ranks, " ".join(extra))
            self.assert_same_sph_run(plain, out, label)
            s = summary(out)
            self.assertEqual(s["mpi_ranks"], ranks, label)
            if ranks > 1:
                self.assertEqual(s["diagnostics"]["mpi_ranks"], ranks, label)
                self.assertGreater(s["diagnostics"]["mpi_exchange_bytes_per_step"], 0, label)
                self.assertGreaterEqual(s["diagnostics"]["mpi_exchange_seconds"], 0, label)
        return s

    def test_sph_on_one_rank_is_the_plain_run_bit_for_bit(self):
        s = self.check_sph_runs("column_collapse_sph.toml", SPH_COLUMN, "one", [(1,)])
        self.assertNotIn("mpi_exchange_seconds", s["diagnostics"])  # the plain code path

    def test_sph_collapse_on_2_3_4_ranks_is_the_plain_run_bit_for_bit(self):
        s = self.check_sph_runs("column_collapse_sph.toml", SPH_COLUMN, "column",
                                [(2,), (3,), (4,)])
        self.assertGreater(s["diagnostics"]["mpi_fewest_particles"], 0)  # 5 chunks, 4 ranks

    def test_sph_drum_on_2_3_4_ranks_is_the_plain_run_bit_for_bit(self):
        self.check_sph_runs("drum_sph.toml", SPH_DRUM, "drum", [(2,), (3,), (4,)])

    def test_sph_ranks_with_two_threads_each_are_the_plain_run_bit_for_bit(self):
        self.check_sph_runs("column_collapse_sph.toml", SPH_COLUMN, "hybrid",
                            [(2, "--threads", "2")])

    def test_sph_gate_removal_and_gradient_correction_on_ranks_are_the_plain_run(self):
        # The gate's removal rebuilds the list inside a step; the gradient correction shares
        # nine accumulators per halo row instead of five.
        case = dict(SPH_COLUMN, **{"column.gate_removal_time": 0.005,
                                   "sph.gradient_correction": True})
        self.check_sph_runs("column_collapse_sph.toml", case, "gate", [(3,)])

    def test_sph_ranks_without_a_chunk_are_the_plain_run_bit_for_bit(self):
        # 16 particles across: 128 particles in one chunk of rows; three of four ranks own none.
        case = dict(SPH_COLUMN, **{"sph.particles_across_width": 16})
        s = self.check_sph_runs("column_collapse_sph.toml", case, "empty", [(4,)])
        self.assertEqual(s["diagnostics"]["mpi_fewest_particles"], 0)

    def test_sph_restart_of_a_2_rank_run_on_3_ranks_and_without_mpi_is_the_straight_run(self):
        d = fresh_dir("mpi_sph_restart")
        straight, moved = os.path.join(d, "straight"), os.path.join(d, "moved")
        code, text = plain_run("column_collapse_sph.toml", SPH_COLUMN, straight)
        self.assertEqual(code, 0, text)
        code, text = mpi_run(2, "column_collapse_sph.toml", SPH_COLUMN, moved, "--stop-at",
                             "0.012")
        self.assertEqual(code, 1, text)  # stopped as asked, with a checkpoint
        plain = os.path.join(d, "plain")  # the same checkpoint continued without MPI
        shutil.copytree(moved, plain)
        r = subprocess.run([BINARY, "run", "--restart", plain, "--quiet", "--threads", "1"],
                           capture_output=True, text=True, timeout=600)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        r = subprocess.run([MPIRUN, "--oversubscribe", "-np", "3", BINARY, "run", "--restart",
                            moved, "--quiet", "--threads", "1"],
                           capture_output=True, text=True, env=ENV, timeout=600)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        for out, label in ((moved, "2 then 3 ranks"), (plain, "2 ranks then none")):
            self.assert_same_sph_run(straight, out, label)
            self.assertTrue(summary(out)["restarted"], label)
        self.assertEqual(summary(moved)["mpi_ranks"], 3)

    def test_sph_blow_up_stops_every_rank_with_one_message(self):
        d = fresh_dir("mpi_sph_blow_up")
        out = os.path.join(d, "run")
        # Δt 20 times the CFL limit.
        case = dict(SPH_COLUMN, **{"sph.time_step": 6e-4, "sph.accept_time_step": True,
                                   "case.end_time": 0.5})
        code, text = mpi_run(2, "column_collapse_sph.toml", case, out)
        self.assertEqual(code, 1, text)
        self.assertEqual(text.count("granflow: run failed:"), 1, text)
        self.assertIn("blew up", text)
        self.assertTrue(os.path.exists(os.path.join(out, "checkpoint.bin")))

    def test_sph_refuses_bricks_and_studies_refuse_several_ranks_once(self):
        d = fresh_dir("mpi_refuse")
        code, text = mpi_run(2, "column_collapse_sph.toml", {"case.end_time": 0.01},
                             os.path.join(d, "sph"), "--bricks", "2x1")
        self.assertEqual(code, 2, text)
        self.assertEqual(text.count("granflow: error:"), 1, text)
        self.assertIn("--bricks 2x1", text)
        r = subprocess.run([MPIRUN, "--oversubscribe", "-np", "2", BINARY, "sweep",
                            case_file("column_collapse_dem.toml"), "--vary", "dem.friction=0.3,0.4",
                            "--out", os.path.join(d, "sweep")],
                           capture_output=True, text=True, env=ENV, timeout=120)
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertIn("without mpirun", r.stdout + r.stderr)


if __name__ == "__main__":
    unittest.main()
