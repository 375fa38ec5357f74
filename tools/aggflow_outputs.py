"""Load aggflow's outputs into Python: one run directory, or a sweep or compare directory.

    import sys; sys.path.insert(0, "/path/to/aggflow/tools")   # or PYTHONPATH=.../tools
    import aggflow_outputs as ao

    run = ao.Run("out/reference")
    run.summary["df_final"]               # summary.json as a dict
    run.timeseries["df"]                  # timeseries.csv: column name -> numpy array
    t = run.trajectory                    # trajectory.h5 (H5MD), in SI units
    t.position.shape                      # (frames, N, 3) in m; t.time (s), t.step, t.velocity (m/s),
                                          # t.angular_velocity (1/s), t.radius (m), t.mass (kg),
                                          # t.observables["df"], ["rg"] (m), ["n_clusters"], ["n_bonds"]

    study = ao.Study("out/sweep-reduced") # a sweep (results.csv) or a compare (compare.json) directory
    study.results["mean_df"]              # results.csv: column -> numpy array (floats; empty cells NaN)
    study.cases["a01_ffp1e-09_fn10_ft1"]  # a Run per case, in the sweep's order
    ao.result_rows("out/sweep-reduced")   # results.csv as a list of dicts of strings (no numpy needed)
    ao.case_summary("out/sweep-reduced", "a01_ffp1e-09_fn10_ft1")   # one case's summary.json
    ao.load_fields("out/ibm", "fluid-perturbation", frame=-1)        # one frame of a lattice field file

Names: `load_X(path)` reads one file (or the file X of a run directory) into plain data or arrays;
`result_rows`, `load_rows` and `case_summary` need neither numpy nor h5py; `Run`, `Study` and
`Trajectory` read lazily. Every tool in tools/ that reads aggflow's outputs goes through this module.

Units: the H5MD file stores lengths in nm (the `unit` attribute of each dataset says so);
`load_trajectory` converts every dataset with a `unit` to SI, so arrays are in m, s, kg as in the
configs and summary.json. Files of older versions (lengths in m) load the same way.

Needs numpy for arrays and h5py for trajectories (Debian: python3-numpy, python3-h5py); the
functions that return plain Python data (summary, result_rows) need neither.
Formats: docs/composing-runs.md "Outputs" and docs/studies.md.
"""
import csv
import json
import os

# SI value of one unit, for the unit strings aggflow writes (and the usual ones of other H5MD writers).
_SI = {
    "m": 1.0, "mm": 1e-3, "um": 1e-6, "nm": 1e-9, "Ang": 1e-10, "Angstrom": 1e-10, "A": 1e-10, "pm": 1e-12,
    "s": 1.0, "ms": 1e-3, "us": 1e-6, "ns": 1e-9, "ps": 1e-12, "fs": 1e-15,
    "kg": 1.0, "g": 1e-3,
}


def si_factor(unit):
    """Factor from `unit` (H5MD unit string: space-separated symbols with optional integer exponents,
    e.g. 'nm', 'm s-1', 's-1', 'kg m-3') to SI base units."""
    f = 1.0
    for tok in unit.split():
        sym = tok.rstrip("-0123456789")
        exp = int(tok[len(sym):]) if len(sym) < len(tok) else 1
        if sym not in _SI:
            raise ValueError(f"unit '{unit}': unknown symbol '{sym}'")
        f *= _SI[sym] ** exp
    return f


def _text(v):
    # h5py gives str for variable-length strings, bytes for fixed-length ones (H5MD's author, creator)
    return v.decode() if isinstance(v, bytes) else str(v)


def load_summary(run_dir):
    """summary.json of a run directory as a dict ({} if the run wrote none yet)."""
    p = os.path.join(run_dir, "summary.json")
    if not os.path.exists(p):
        return {}
    with open(p) as f:
        return json.load(f)


def _read_csv_columns(path):
    import numpy as np

    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        return {}
    header, body = rows[0], rows[1:]
    cols = {}
    for k, name in enumerate(header):
        vals = [r[k] if k < len(r) else "" for r in body]
        try:
            cols[name] = np.array([float(v) if v != "" else np.nan for v in vals])
        except ValueError:  # a text column (case ids, outcome)
            cols[name] = np.array(vals, dtype=object)
    return cols


def load_timeseries(run_dir):
    """timeseries.csv of a run directory: column name -> numpy array (time_s, strain, df, rg_m, ...)."""
    return _read_csv_columns(os.path.join(run_dir, "timeseries.csv"))


class Trajectory:
    """The particle group `aggregate` of an aggflow H5MD file, in SI units (see the module's doc)."""

    def __init__(self, path, frames=None):
        import h5py
        import numpy as np

        self.path = path
        sel = slice(None) if frames is None else frames
        with h5py.File(path, "r") as f:
            g = f["particles/aggregate"]

            def si(ds, index=()):
                a = np.array(ds[index]) if index != () else np.array(ds)
                return a * si_factor(_text(ds.attrs["unit"])) if "unit" in ds.attrs else a

            self.step = np.array(g["position/step"][sel])
            self.time = si(g["position/time"], sel)
            self.position = si(g["position/value"], sel)
            self.velocity = si(g["velocity/value"], sel) if "velocity" in g else None
            self.angular_velocity = si(g["angular_velocity/value"], sel) if "angular_velocity" in g else None
            self.radius = si(g["radius"]) if "radius" in g else None
            self.mass = si(g["mass"]) if "mass" in g else None
            self.observables = {k: si(f["observables"][k]["value"], sel) for k in f.get("observables", {})}
            self.bonds = np.array(f["connectivity/aggregate/bonds/value"][sel]) if "connectivity/aggregate/bonds" in f else None
            self.author = _text(f["h5md/author"].attrs["name"]) if "h5md/author" in f else None
            self.creator = {k: _text(v) for k, v in f["h5md/creator"].attrs.items()} if "h5md/creator" in f else {}
            self.config = json.loads(_text(f["parameters"].attrs["config"])) if "parameters" in f else {}

    @property
    def n_frames(self):
        return len(self.step)

    @property
    def n_particles(self):
        return self.position.shape[1]

    def bonds_at(self, k):
        """Bonds of frame k as an (n, 2) array of particle indices (the file pads with -1)."""
        b = self.bonds[k]
        return b[b[:, 0] >= 0]


def load_trajectory(path, frames=None):
    """A run directory's trajectory.h5, or an H5MD file given by path; `frames` (an index or slice)
    reads part of it."""
    if os.path.isdir(path):
        path = os.path.join(path, "trajectory.h5")
    return Trajectory(path, frames)


class Run:
    """One run directory (aggflow run --out DIR, or a sweep's cases/<id>/); files are read on first use."""

    def __init__(self, run_dir):
        self.dir = run_dir
        self.id = os.path.basename(os.path.normpath(run_dir))
        self._summary = self._timeseries = self._trajectory = None

    @property
    def summary(self):
        if self._summary is None:
            self._summary = load_summary(self.dir)
        return self._summary

    @property
    def timeseries(self):
        if self._timeseries is None:
            self._timeseries = load_timeseries(self.dir)
        return self._timeseries

    @property
    def trajectory(self):
        if self._trajectory is None:
            self._trajectory = load_trajectory(self.dir)
        return self._trajectory

    @property
    def case(self):
        """case.json of a sweep or compare case (its id, base config, overrides), {} for a plain run."""
        p = os.path.join(self.dir, "case.json")
        if not os.path.exists(p):
            return {}
        with open(p) as f:
            return json.load(f)


def load_rows(path):
    """A CSV file that aggflow or its tools write (results.csv, failures.csv, comparison.csv, a study
    folder's per_case.csv) as a list of dicts of strings, one per row; [] if the file is absent."""
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def result_rows(study_dir, name="results.csv"):
    """results.csv (or failures.csv, comparison.csv) of a sweep or compare directory: load_rows."""
    return load_rows(os.path.join(study_dir, name))


def case_summary(study_dir, case_id):
    """summary.json of case `case_id` of a sweep or compare directory ({} if it wrote none)."""
    return load_summary(os.path.join(study_dir, "cases", case_id))


def case_run_id(row):
    """The case whose files hold a results.csv row's run: its `ran_as` (a merge_equal_ratios sweep's
    case reported from one of equal force ratios), else the row's own case."""
    return row.get("ran_as") or row["case"]


class Fields:
    """One frame of a lattice field file (fluid.h5, fluid-perturbation.h5; docs/lbm.md, "Output"):
    the file's attributes, the frame's time and its datasets as numpy arrays indexed [z, y, x]."""

    def __init__(self, path, frame=-1):
        import h5py
        import numpy as np

        self.path = path
        with h5py.File(path, "r") as f:
            self.attrs = {k: (_text(v) if isinstance(v, (bytes, str)) else v) for k, v in f.attrs.items()}
            self.frames = sorted(f["fields"].keys())
            g = f["fields"][self.frames[frame]]
            self.time_s = float(g.attrs["time_s"])
            self.data = {k: np.array(v) for k, v in g.items()}


def load_fields(run_dir, name="fluid", frame=-1):
    """Frame `frame` (default the last) of RUN_DIR/NAME.h5, a lattice run's field file: Fields."""
    return Fields(os.path.join(run_dir, name + ".h5"), frame)


class Study:
    """A sweep (sweep.json, results.csv, failures.csv) or compare (compare.json, comparison.csv) directory."""

    def __init__(self, study_dir):
        self.dir = study_dir
        self.meta = {}
        for kind in ("sweep", "compare"):
            p = os.path.join(study_dir, kind + ".json")
            if os.path.exists(p):
                self.kind = kind
                with open(p) as f:
                    self.meta = json.load(f)
                break
        else:
            raise FileNotFoundError(f"{study_dir}: neither sweep.json nor compare.json (not an aggflow sweep/compare output)")
        ids = [c["id"] for c in self.meta.get("cases", [])] or [v["variant"] for v in self.meta.get("variants", [])]
        # a case of a merge_equal_ratios sweep that ran as another reads that one's files
        ran_as = {c["id"]: c["ran_as"] for c in self.meta.get("cases", []) if c.get("ran_as")}
        self.cases = {i: Run(os.path.join(study_dir, "cases", ran_as.get(i, i))) for i in ids}
        self._results = None

    @property
    def results(self):
        """results.csv (sweep) or comparison.csv (compare): column -> numpy array."""
        if self._results is None:
            name = "results.csv" if self.kind == "sweep" else "comparison.csv"
            p = os.path.join(self.dir, name)
            self._results = _read_csv_columns(p) if os.path.exists(p) else {}
        return self._results

    @property
    def failures(self):
        return result_rows(self.dir, "failures.csv")


_REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def display_path(path, root=_REPO):
    """`path` relative to the repository when it lies inside it, else its file name: what figure
    titles and reports show, so that they carry no absolute path of the machine that made them."""
    rel = os.path.relpath(os.path.abspath(path), root)
    return os.path.basename(os.path.normpath(path)) if rel.startswith("..") else rel


def run_title(run_dir):
    """'CASE (CONFIG)' for a figure title: a sweep or compare case names its id and the sweep or
    compare file; a plain run its directory name and its config (from run.log), paths relative to the
    repository."""
    run = Run(run_dir)
    case = run.case
    if case:
        parent = os.path.dirname(os.path.dirname(os.path.abspath(run_dir)))
        for kind in ("compare", "sweep"):
            p = os.path.join(parent, kind + ".json")
            if os.path.exists(p):
                with open(p) as f:
                    study_file = json.load(f).get(kind)
                if study_file:
                    return f"{case.get('id', run.id)} ({display_path(study_file)})"
        return f"{case.get('id', run.id)} ({display_path(case['base'])})" if "base" in case else case.get("id", run.id)
    log = os.path.join(run_dir, "run.log")
    if os.path.exists(log):
        with open(log) as f:
            for line in f:
                # aggflow's first line: "aggflow VERSION (BUILD) | config PATH | output DIR"
                if "| config " in line:
                    cfg = line.split("| config ", 1)[1].split(" | ", 1)[0].strip()
                    return f"{run.id} ({display_path(cfg) if os.path.isabs(cfg) else cfg})"
    return run.id
