"""ihsim from Python: ctypes over libihsim.so (the C library's public API, include/ihsim/ihsim.h).

    import ihsim
    r = ihsim.run("scenarios/bump.ini", set={"solver.rtol": 1e-6})
    r.trace["pitch_deg"]          # numpy array by column name (units in the names)
    r.summary["pitch_max_deg"]    # the summary.json content as a dict
    r.metric("pitch_max_deg")     # the same through the library's metric table (ihsim.metrics())
    r.frame()                     # a pandas DataFrame, when pandas is installed

    m = ihsim.Model("scenarios/bump.ini")   # loaded once; m.set("body.mass_kg", 7000) changes it
    lin = m.linearize()           # numpy A, B, C, D with lin.states, lin.inputs, lin.outputs
    mag, phase = m.frf("road_fl_m", ["az_mps2"], f_Hz)   # include/ihsim/ihsim_analysis.h
    m.modes(); m.props(); m.trim(); m.run()
    c = ihsim.Model("scenarios/fishhook.ini").critical_speed(30 / 3.6, 60 / 3.6)  # ihsim_study.h, m/s
    ihsim.pareto_front([[1, 2], [2, 1], [2, 2]], minimise=[True, True])    # -> [True, True, False]

The library is found from IHSIM_LIB, then build/libihsim.so beside this package's repository,
then the prefix this package is installed in (make install), then pkg-config, then the system's
library path. Runs release the GIL, so ihsim.batch runs them in
threads; every run has its own state in the library.
"""
import ctypes
import csv
import ctypes.util
import io
import json
import math
import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from . import _abi

__all__ = ["run", "batch", "Plan", "table", "Result", "Error", "version", "Model", "Linear", "default_def", "load_vehicle",
           "load_suspension", "load_scenario", "load_design", "size", "suspension_props", "mode_stiffness",
           "compliance_of", "modes_of", "run_scenario", "corner_names", "ride_coordinates", "to_ini", "metrics",
           "pareto_front", "rank_order", "competition_rank", "Bracket", "FixedBody", "suspension_vary", "vpi",
           "Synth", "wiring_canonical", "wiring_of_suspension", "load_suspension_text", "suspension_file_text",
           "key_reference", "manifest_ok", "manifest_verify", "synth", "sweep"]

IH_OK = 0
IH_ERR_INPUT = 2


class Error(RuntimeError):
    """A run or a load that failed: the library's message names file, line and key."""

    def __init__(self, status, message):
        super().__init__(message)
        self.status = status


_SOVERSION = 5  # IH_SOVERSION of include/ihsim/ihsim.h: the library this mirror of its structs matches


def _pkgconfig_var(name):
    import subprocess
    try:
        out = subprocess.run(["pkg-config", "--variable=" + name, "ihsim"], capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 and out.stdout.strip() else None


def _find_library():
    """IHSIM_LIB; the repository's build/; the prefix this package is installed in (PREFIX/lib/python3/
    dist-packages/ihsim -> PREFIX/lib); pkg-config's libdir; the system's library path."""
    env = os.environ.get("IHSIM_LIB")
    if env:
        return env
    here = os.path.dirname(os.path.abspath(__file__))
    candidates = [os.path.join(here, "..", "..", "build", "libihsim.so"),
                  os.path.join(here, "..", "..", "..", "libihsim.so.%d" % _SOVERSION)]
    libdir = _pkgconfig_var("libdir")
    if libdir:  # ihsim.pc's soname must be the one this package mirrors
        if _pkgconfig_var("soname") in (None, "libihsim.so.%d" % _SOVERSION):
            candidates.append(os.path.join(libdir, "libihsim.so.%d" % _SOVERSION))
    for c in candidates:
        if os.path.exists(c):
            return os.path.normpath(c)
    found = ctypes.util.find_library("ihsim")
    if found and found.endswith(".so.%d" % _SOVERSION):
        return found
    raise OSError("libihsim.so not found: install ihsim (make install PREFIX=...; pkg-config must find ihsim.pc), "
                  "or set IHSIM_LIB to the library's path")


_lib = _abi.bind(ctypes.CDLL(_find_library()))  # every IH_API function with its prototype

# the generated mirror of the headers' structs (python/ihsim/_abi.py, make pyabi); each begins with
# `size`, checked by the library, so a mirror that no longer matches gives Error (status 2)
_Event, _Options, _Linear = _abi.ih_event, _abi.ih_run_options, _abi.ih_linear
_Trim, _Mode, _Props = _abi.ih_trim_result, _abi.ih_mode, _abi.ih_props
_COLUMNS_FN, _ROW_FN, _EVENT_FN = (dict(_Options._fields_)[k] for k in ("on_columns", "on_row", "on_event"))
_Metric = _abi.ih_metric
if _lib.ih_summary_size() != ctypes.sizeof(_abi.ih_summary):  # the one struct the library fills without a caller's size
    raise OSError(f"{_lib._name}: ih_summary is {_lib.ih_summary_size()} bytes there, {ctypes.sizeof(_abi.ih_summary)} "
                  "in this package: install the library and the package of one version")
_P = ctypes.POINTER
_libc = ctypes.CDLL(None)  # fopen/fclose for ih_linear_write's FILE *
_libc.fopen.restype, _libc.fopen.argtypes = ctypes.c_void_p, [ctypes.c_char_p, ctypes.c_char_p]
_libc.fclose.argtypes = [ctypes.c_void_p]
_libc.open_memstream.restype = ctypes.c_void_p  # the text of ih_write_key_reference, ih_suspension_write
_libc.open_memstream.argtypes = [ctypes.POINTER(ctypes.c_void_p), ctypes.POINTER(ctypes.c_size_t)]
_libc.free.argtypes = [ctypes.c_void_p]


def _written_text(write):
    """What write(FILE *) writes, as a str (a glibc memory stream)."""
    buf, n = ctypes.c_void_p(), ctypes.c_size_t()
    f = _libc.open_memstream(ctypes.byref(buf), ctypes.byref(n))
    if not f:
        raise MemoryError("open_memstream")
    try:
        write(f)
    finally:
        rc = _libc.fclose(f)
    try:
        text = ctypes.string_at(buf, n.value).decode(errors="replace") if buf.value else ""
    finally:
        _libc.free(buf)
    if rc != 0:
        raise Error(3, "cannot write the text")
    return text

# IH_API functions the package binds (every one, in _abi) but does not wrap, and why
_OUTPUT_FILES = "the safe output files of C clients (ihsim_io.h): Python writes with tempfile and os.replace"
_READERS = "an input reader of C clients (ihsim_io.h): Python reads with open(), numpy.loadtxt, float() and hashlib"
_C_ONLY = {"ih_run_scenario": "the C one-call shortcut of ih_run without options: run_scenario wraps ih_run",
           "ih_set_error_text": "a C client's own failure into ih_last_error; Python raises its exceptions",
           **{n: _OUTPUT_FILES for n in ("ih_file_open", "ih_file_open_path", "ih_file_stream", "ih_file_commit",
                                         "ih_file_abort", "ih_mkdirs", "ih_path_join", "ih_file_set_new", "ih_file_set_open", "ih_file_set_commit",
                                         "ih_file_set_abort", "ih_dir_recover", "ih_manifest_older")},
           **{n: _READERS for n in ("ih_read_text", "ih_csv_read_sized", "ih_csv_col", "ih_csv_free", "ih_parse_double",
                                    "ih_parse_long", "ih_echo", "ih_fnv", "ih_fnv_file")},
           "ih_model_sis_put": "seeds the SIS cache of another process (a study's forked workers); Python's runs "
                                "share one process's cache: Model.sis and every later run take it",
           "ih_plan_variants": "a plan's runs with more --sets: the library's critical-speed study makes its rounds "
                               "with it (ih_critical_study_next), which batch(critical_speed=...) runs",
           "ih_batch_run_failed": "records a crashed worker process's run (the CLI's fork pool); Python's runs are "
                                  "threads of one process, each ending in ih_batch_run",
           **{n: "a row's status for a C client's messages; Python takes every column from ih_batch_table_csv"
              for n in ("ih_batch_table_count", "ih_batch_table_status", "ih_batch_table_message", "ih_batch_table_not_ok")},
           "ih_critical_study_not_found": "the CLI's exit status; Python returns critical.csv's rows (status per run)",
           "ih_synth_row_write": "a row as a chunk file's CSV line (the CLI's --show): Python has rows as dicts "
                                 "(Synth.evaluate) and the catalogue ihsim.synth reads back",
           **{n: "the comparison tables' writer and text cells, for C clients that render tables: Python returns the "
                 "library's tables (summary.csv, critical.csv, catalogue.csv, ranking.csv) as DataFrames and the "
                 "Markdown files the library wrote"
              for n in ("ih_table_deciding", "ih_table_metrics", "ih_table_metric_find", "ih_table_floor", "ih_table_differ",
                        "ih_table_column_format", "ih_table_number", "ih_table_header", "ih_table_is_best", "ih_table_cell",
                        "ih_table_write", "ih_table_critical_columns", "ih_table_critical_note",
                        "ih_table_write_metric_reference", "ih_csv_cell", "ih_csv_uncell", "ih_md_escape", "ih_md_text",
                        "ih_natcmp")},
           "ih_sweep_speed": "a round's point's speed: Python's threads read it from the ih_sweep_point ih_sweep_run gives",
           **{n: "definitions are dicts here, copied with copy.deepcopy"
              for n in ("ih_suspension_def_copy", "ih_vehicle_def_copy", "ih_scenario_def_copy")}}


_CriticalRun, _CriticalDef, _CriticalResult = _abi.ih_critical_run, _abi.ih_critical_def, _abi.ih_critical_result
_CRITICAL_RUN_FN = dict(_CriticalDef._fields_)["on_run"]
_CRITERIA = {"lift": _abi.IH_CRITERION_LIFT, "height": _abi.IH_CRITERION_LIFT_HEIGHT, "rollover": _abi.IH_CRITERION_ROLLOVER}
_BRACKET_STATES = ("running", "found", "met_at_lo", "not_met")  # ih_bracket_state


def _doubles(values, what, ndim):
    a = np.ascontiguousarray(np.asarray(values, dtype=float))
    if a.ndim != ndim:
        raise ValueError(f"{what}: {a.ndim}-dimensional (valid: {ndim}-dimensional)")
    return a, a.ctypes.data_as(_P(ctypes.c_double))


def _ints(values):
    a = (ctypes.c_int * max(len(values), 1))(*[1 if v else 0 for v in values])
    return a


def pareto_front(objectives, minimise, eligible=None):
    """The non-dominated rows of objectives (n x nobj; ih_pareto_front): a numpy bool array of n.
    minimise[k] True: lower is better in objective k, False: higher. eligible (n bools, None: all)
    limits both the candidates and the rows that can dominate them. A NaN objective neither
    dominates nor is dominated through that objective."""
    a, ptr = _doubles(objectives, "objectives", 2)
    n, nobj = a.shape
    if len(minimise) != nobj:
        raise ValueError(f"minimise: {len(minimise)} values (valid: one per objective, {nobj})")
    if eligible is not None and len(eligible) != n:
        raise ValueError(f"eligible: {len(eligible)} values (valid: one per row, {n})")
    out = (ctypes.c_int * max(n, 1))()
    _check(_lib.ih_pareto_front(ptr, n, nobj, _ints(minimise), None if eligible is None else _ints(eligible), out))
    return np.array(out[:n], dtype=bool)


def rank_order(keys):
    """Indices of the rows of keys (n x nkey, or n scores) best first (ih_rank_order): lower is better,
    key by key, NaN after every number, ties by index."""
    a = np.asarray(keys, dtype=float)
    a, ptr = _doubles(a.reshape(len(a), -1) if a.ndim == 1 else a, "keys", 2)
    out = (ctypes.c_int * max(a.shape[0], 1))()
    _check(_lib.ih_rank_order(ptr, a.shape[0], a.shape[1], out))
    return list(out[:a.shape[0]])


def competition_rank(keys, floor_abs=None):
    """Competition ranks of keys, lower is better (ih_competition_rank): 1 + the keys ahead by more
    than the larger of the two noise floors (floor_abs, the keys' unit; None: 0); NaN: rank 0."""
    k, kp = _doubles(keys, "keys", 1)
    f = fp = None
    if floor_abs is not None:
        f, fp = _doubles(floor_abs, "floor_abs", 1)
        if len(f) != len(k):
            raise ValueError(f"floor_abs: {len(f)} values (valid: one per key, {len(k)})")
    out = (ctypes.c_int * max(len(k), 1))()
    _check(_lib.ih_competition_rank(kp, fp, len(k), out))
    return list(out[:len(k)])


def version():
    """The library's version string."""
    return _lib.ih_version().decode()


def _check(status):
    if status != IH_OK:
        raise Error(status, _lib.ih_last_error().decode(errors="replace"))


def _text(value, what):
    """A str or path-like argument as bytes for the library; bytes are taken as they are. NUL
    characters are refused (C would cut the text there)."""
    if isinstance(value, bytes):
        raw = value
    elif isinstance(value, (str, os.PathLike)):
        raw = os.fsencode(value) if isinstance(value, os.PathLike) else value.encode()
    else:
        raise TypeError(f"{what} must be a str, bytes or path, not {type(value).__name__}")
    if b"\0" in raw:
        raise ValueError(f"{what} contains a NUL character: {value!r}")
    return raw


def _assignments(settings):
    if settings is not None and not isinstance(settings, dict):
        raise TypeError(f"set must be a dict {{'section.key': value}}, not {type(settings).__name__}")
    out = []
    for key, value in (settings or {}).items():
        if isinstance(value, bool):
            value = "true" if value else "false"
        elif isinstance(value, float):
            value = repr(value)
        out.append(f"{key}={value}")
    return out


def metrics():
    """The library's metric table (ih_metric_info), in summary.json's order: a list of dicts with
    name (summary.json's key, unit suffix included), unit ("-" a ratio, "1" a count, "" yes/no),
    label, description, better (-1 lower, +1 higher, 0 neither), floor (the comparison tables' noise
    floor; 0: not compared), handling_only and study (a study's result, not a run's)."""
    out = []
    for i in range(_lib.ih_metric_count()):
        m = _lib.ih_metric_info(i).contents
        out.append({"name": m.name.decode(), "unit": m.unit.decode(), "label": m.label.decode(),
                    "description": m.description.decode(), "better": m.better, "floor": m.floor,
                    "handling_only": bool(m.handling_only), "study": bool(m.study)})
    return out


class Result:
    """One run: trace (dict of numpy arrays by column name), summary (dict), events (list);
    metric(name) reads the run's ih_summary through the library's metric table."""

    def __init__(self, columns, rows, summary, events, raw=None):
        data = np.array(rows, dtype=float).reshape(len(rows), len(columns))
        self.columns = list(columns)
        self.trace = {name: data[:, i].copy() for i, name in enumerate(columns)}
        self.summary = summary
        self.events = events
        self._raw = raw  # the run's ih_summary (the generated mirror of the struct)

    def metric(self, name):
        """The metric name of the run (ih_result_get): a float in the metric's unit, yes/no as 1.0
        or 0.0, NaN where summary.json has null; ihsim.Error (the library's message) for a name
        that is not in ihsim.metrics() or a study's."""
        if self._raw is None:
            raise Error(IH_ERR_INPUT, "metric: this result holds no run summary")
        v = ctypes.c_double()
        _check(_lib.ih_result_get(ctypes.byref(self._raw), _text(name, "metric"), ctypes.byref(v)))
        return v.value

    def frame(self):
        """The trace as a pandas DataFrame (ImportError without pandas)."""
        import pandas as pd
        return pd.DataFrame(self.trace, columns=self.columns)

    def __repr__(self):
        return (f"<ihsim.Result {self.summary.get('scenario')} / {self.summary.get('suspension')}: "
                f"{len(next(iter(self.trace.values()), []))} rows, status {self.summary.get('status')}>")


def _run_model(model, outdir=None, stop=None, fsync=False):
    columns, rows, events = [], [], []

    def on_columns(_user, ncol, names):
        columns.extend(names[i].decode() for i in range(ncol))
        return 0

    raised = []

    def on_row(_user, ncol, values):
        row = np.ctypeslib.as_array(values, shape=(ncol,)).copy()
        rows.append(row)
        if stop is None:
            return 0
        try:
            return 1 if stop(dict(zip(columns, row))) else 0
        except BaseException as e:  # ctypes would print and drop it: end the run, raise it after
            raised.append(e)
            return 1

    def on_event(_user, e):
        ev = e.contents
        events.append({"t_s": ev.t_s, "corner": _CORNERS[ev.corner], "kind": ev.kind.decode(), "what": ev.what.decode()})
        return 0

    text = ctypes.c_char_p()
    opt = _lib.ih_run_default_options()
    opt.outdir = _text(outdir, "outdir") if outdir is not None else None
    opt.on_columns, opt.on_row, opt.on_event = _COLUMNS_FN(on_columns), _ROW_FN(on_row), _EVENT_FN(on_event)
    opt.summary_json, opt.fsync = ctypes.pointer(text), 1 if fsync else 0
    raw = _abi.ih_summary()  # the run's summary struct, read by Result.metric (ih_result_get)
    raw.size = ctypes.sizeof(raw)
    status = _lib.ih_model_run(model, ctypes.byref(opt), ctypes.byref(raw))
    summary = {}
    if text.value:
        summary = json.loads(text.value.decode())
        _lib.ih_free(ctypes.cast(text, ctypes.c_void_p))
    if raised:
        raise raised[0]
    if status != IH_OK and not rows:
        _check(status)
    result = Result(columns, rows, summary, events, raw)
    if status != IH_OK:
        err = Error(status, _lib.ih_last_error().decode(errors="replace"))
        err.result = result  # the trace up to a solver failure
        raise err
    return result


def run(scenario, set=None, outdir=None, stop=None, fsync=False):
    """Run a scenario file with overrides set={"section.key": value} (as the CLI's --set).

    outdir: also write trace.csv and summary.json there (fsync=True: each synced before its rename,
    as the CLI's IHSIM_FSYNC=1). stop: a function of each row (a dict by
    column name) that ends the run when it returns True. Raises ihsim.Error on bad input; on a
    solver failure the Error carries .result with the trace up to the failure.
    """
    sets = _assignments(set)
    arr = (ctypes.c_char_p * max(1, len(sets)))(*[_text(s, "a set value") for s in sets])
    model = ctypes.c_void_p()
    _check(_lib.ih_model_load(_text(scenario, "scenario"), arr, len(sets), ctypes.byref(model)))
    try:
        return _run_model(model, outdir, stop, fsync)
    finally:
        _lib.ih_model_free(model)


def _library_text(call):
    """The text a library call returns through a char ** (malloc'd: released with ih_free)."""
    buf = ctypes.c_char_p()
    _check(call(ctypes.byref(buf)))
    try:
        return buf.value.decode()
    finally:
        _lib.ih_free(ctypes.cast(buf, ctypes.c_void_p))


def _csv_columns(text, numeric_after=None):
    """A CSV table of the library (summary.csv, critical.csv, catalogue.csv) as a DataFrame when
    pandas is installed, else a dict of lists: each column after numeric_after (None: every column)
    whose cells are numbers as floats (an empty cell NaN), every other column as the text of its
    cells (as ih_csv_uncell)."""
    def number(c):
        try:
            return float(c) if c != "" else math.nan
        except ValueError:
            return None

    rows = list(csv.reader(io.StringIO(text)))
    head, body = rows[0], rows[1:]
    first = head.index(numeric_after) + 1 if numeric_after is not None else 0
    cols = {}
    for j, name in enumerate(head):
        cells = [r[j] for r in body]
        nums = [number(c) for c in cells] if j >= first else [None]
        # a text cell as written: the library's guard against formula injection (a leading quote
        # before = + - @ tab CR or a quote, ih_csv_cell) taken off again
        text_cells = [c[1:] if len(c) > 1 and c[0] == "'" and c[1] in "=+-@\t\r'" else c for c in cells]
        cols[name] = text_cells if None in nums else nums
    try:
        import pandas as pd
        return pd.DataFrame(cols)
    except ImportError:
        return cols


def _csv_file(path, numeric_after=None):
    """_csv_columns of a file the library wrote."""
    with open(path, newline="") as f:
        return _csv_columns(f.read(), numeric_after)


def _lock_outdir(outdir, shard, merge):
    """batch's lock on OUTDIR, made if missing (a shard takes only its own), as _locked."""
    os.makedirs(outdir, exist_ok=True)
    name = f".ihsim.shard{int(shard[0])}-{int(shard[1])}.lock" if shard is not None and not merge else None
    return _locked(outdir, name, "batch: ")


def _run_plan(h, jobs, resume, keep_sis):
    """Every run of plan handle h into its folder (ih_batch_run) on jobs threads (the library's
    runs release the GIL), a run whose folder holds this plan's result kept when resume; the exit
    statuses as the CLI's workers give them (0 ok, 1 solver, 2 input, 3 I/O)."""
    n = _lib.ih_plan_count(h)
    status = (ctypes.c_int * max(1, n))()
    opt = _lib.ih_run_default_options()
    opt.keep_sis_trace = 1 if keep_sis else 0

    angle = _shared_sis(h, n, resume, jobs) if not keep_sis else {}

    def one(i):
        if resume and _lib.ih_plan_run_done(h, i):
            return
        status[i] = _lib.ih_batch_run(h, i, ctypes.byref(opt), angle.get(i, math.nan))

    _map_threads(one, range(n), jobs)
    return status


def _shared_sis(h, n, resume, jobs):
    """The SIS pre-runs two or more runs share (ih_batch_sis_groups), each run once on jobs threads
    as the CLI does before its runs: {run index: its angle (deg)}; a failed pre-run is left out (its
    runs then make their own and say why)."""
    group, lead, ng = (ctypes.c_int * max(1, n))(), (ctypes.c_int * max(1, n))(), ctypes.c_int()
    _check(_lib.ih_batch_sis_groups(h, 1 if resume else 0, group, lead, ctypes.byref(ng)))

    def pre(g):
        r = _abi.ih_plan_run()
        _check(_lib.ih_plan_get_sized(h, lead[g], ctypes.byref(r), ctypes.sizeof(r)))
        v = ctypes.c_double(math.nan)
        ok = _lib.ih_model_sis(r.model, None, ctypes.byref(v)) == 0 and math.isfinite(v.value)
        return v.value if ok else None

    deg = _map_threads(pre, range(ng.value), jobs)
    return {i: deg[group[i]] for i in range(n) if group[i] >= 0 and deg[group[i]] is not None}


def _check_baseline(plan, baseline):
    """A baseline that names no run: ihsim.Error with the library's message, before any run."""
    names = plan.suspension_names or ["default"]
    if baseline is None or baseline in names:
        return
    t = ctypes.c_void_p()
    _check(_lib.ih_batch_table_read(plan._h, None, ctypes.byref(t)))
    try:
        _check(_lib.ih_batch_table_write(t, _text(baseline, "baseline"), None))  # refused before anything is written
    finally:
        _lib.ih_batch_table_free(t)


def _tables(plan, status, baseline, write):
    """The plan's folders read back (ih_batch_table), OUTDIR's tables written (write), summary.csv's rows."""
    t = ctypes.c_void_p()
    _check(_lib.ih_batch_table_read(plan._h, status, ctypes.byref(t)))
    try:
        if write:
            _check(_lib.ih_batch_table_write(t, _text(baseline, "baseline") if baseline is not None else None, None))
        text = _library_text(lambda buf: _lib.ih_batch_table_csv(t, buf))
    finally:
        _lib.ih_batch_table_free(t)
    return _csv_columns(text, "inputs_fingerprint")


def _critical_def(critical_speed, criterion, resolution, baseline):
    if criterion not in _CRITERIA and criterion != "load":
        raise ValueError(f"criterion {criterion!r} (valid: lift, height, rollover)")
    d = _lib.ih_critical_study_default_def()
    d.lo_kmh, d.hi_kmh = float(critical_speed[0]), float(critical_speed[1])
    d.resolution_kmh = float(resolution)
    d.criterion = _CRITERIA.get(criterion, _abi.IH_CRITERION_LIFT)
    keep = _text(baseline, "baseline") if baseline is not None else None
    d.baseline = keep
    return d, keep


def _critical(s, jobs, resume, merge, keep_sis, write):
    """batch --critical-speed: the rounds of the library's study s (ih_critical_study), each run
    on threads; OUTDIR/critical.csv and critical.md (write); critical.csv's rows."""
    while True:
        r = ctypes.c_void_p()
        _check(_lib.ih_critical_study_next(s, ctypes.byref(r)))
        if not r.value:
            break
        status = None if merge else _run_plan(r, jobs, resume, keep_sis)
        _check(_lib.ih_critical_study_take(s, status))
    if write:
        _check(_lib.ih_critical_study_write(s, None))
    text = _library_text(lambda buf: _lib.ih_critical_study_text(s, 1, buf))
    return _csv_columns(text, "status")


def batch(scenarios, suspensions=None, set=None, vary=None, jobs=2, outdir="out/batch", baseline=None, resume=False,
          merge=False, shard=None, keep_sis=False, critical_speed=None, criterion="lift", resolution=0.5):
    """`ihsim batch` from Python: every scenario x suspension x combination of
    vary={"section.key": [values]} into the CLI's folders (OUTDIR/SCENARIO/SUSPENSION[__key=value...],
    the same fingerprints), jobs runs at a time on threads calling the library, then OUTDIR's
    summary.csv, summary.md and timing.csv (the CLI's bytes; baseline: a suspension's name).
    resume keeps the runs whose folder holds this plan's result (the CLI's --resume, either way
    round), merge only rebuilds the tables, shard=(k, n) runs every n-th (no tables: merge them).
    critical_speed=(lo_kmh, hi_kmh): each run becomes a bisection of the entrance speed to
    resolution km/h for criterion (lift, height, rollover): OUTDIR/critical.csv and critical.md.
    Suspensions are taken in the order given (the CLI sorts --suspensions naturally: U1..U4bar, C1..C18).
    Returns summary.csv's (or critical.csv's) rows as a pandas DataFrame when pandas is installed,
    else a dict of lists (numbers as floats, NaN for an empty cell). Errors: ihsim.Error with the
    library's message (a bad plan, baseline, range; OUTDIR in use); a run that fails is a row with
    its status and message, as in the CLI.
    """
    if merge and shard is not None:
        raise ValueError("shard with merge: a shard runs its part, merge builds the tables of all")
    if int(jobs) < 1:
        raise ValueError(f"jobs={jobs!r} (valid: at least 1)")
    with Plan(scenarios, suspensions, set=set, vary=vary, outdir=outdir, shard=shard) as plan:
        _check_baseline(plan, baseline)
        crit = _critical_def(critical_speed, criterion, resolution, baseline) if critical_speed is not None else None
        study = ctypes.c_void_p()
        if crit is not None:  # a bad range or a ride scenario refused before OUTDIR is made, as the CLI
            _check(_lib.ih_critical_study_create(plan._h, ctypes.byref(crit[0]), ctypes.byref(study)))
        fd = -1
        try:
            fd = _lock_outdir(outdir, shard, merge)
            write = shard is None or merge
            if crit is not None:
                return _critical(study, jobs, resume, merge, keep_sis, write)
            status = None if merge else _run_plan(plan._h, jobs, resume, keep_sis)
            return _tables(plan, status, baseline, write)
        finally:
            _lib.ih_dir_unlock(fd)
            _lib.ih_critical_study_free(study)


def table(rows, metrics=("status", "pitch_max_deg", "roll_max_deg", "az_wk_rms_mps2")):
    """Some columns of batch's rows (scenario, suspension and metrics), in the form batch gave them
    (a DataFrame or a dict of lists); a metric no run has is a column of NaN."""
    keys = ["scenario", "suspension", *metrics]
    if hasattr(rows, "reindex"):
        return rows.reindex(columns=keys)
    n = len(rows["scenario"])
    return {k: rows.get(k, [math.nan] * n) for k in keys}


# ---------------------------------------------------------------- models and analyses


def corner_names(naxle=2):
    """The wheel stations in the order of every per-station array and column (ih_station_name)."""
    names, i = [], 0
    while True:
        n = _lib.ih_station_name(naxle, i)
        if n is None:
            return names
        names.append(n.decode())
        i += 1


def ride_coordinates(naxle=2):
    """The ride model's coordinates in the order of compliance and mode shares (ih_ride_coord): body
    heave, roll, pitch and a wheel hop per station."""
    return [_lib.ih_ride_coord(naxle, i).decode() for i in range(_lib.ih_ride_coord_count(naxle))]
_CORNERS = tuple(corner_names())  # events name their corner as summary.json does ("fl")


def _road_class(road_class):
    """None or 0: the tangent; 1..8 or "A".."H": ISO 8608 class for the equivalent linearisation."""
    if road_class is None or road_class == 0:
        return 0
    if isinstance(road_class, str) and len(road_class) == 1 and road_class.upper() in "ABCDEFGH":
        return "ABCDEFGH".index(road_class.upper()) + 1
    if isinstance(road_class, int) and not isinstance(road_class, bool) and 1 <= road_class <= 8:
        return road_class
    raise ValueError(f"road_class {road_class!r} (valid: None, 1..8 or 'A'..'H', ISO 8608)")


def _names(ptr, n):
    return [ptr[i].decode() for i in range(n)]


def _matrix(ptr, rows, cols):
    if rows == 0 or cols == 0:
        return np.zeros((rows, cols))
    return np.ctypeslib.as_array(ptr, shape=(rows * cols,)).reshape(rows, cols).copy()


def _cstrings(items, what):
    return (ctypes.c_char_p * max(1, len(items)))(*[_text(x, what) for x in items])


class _Handle:
    """A library object the Python object owns (its handle _h, released by _free: the name of the
    ih_*_free function): by close(), at the end of a with block, or when collected."""
    _free = None

    def close(self):
        if getattr(self, "_h", None):
            getattr(_lib, self._free)(self._h)
            self._h = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        self.close()


class Plan(_Handle):
    """The runs of `ihsim batch` for the same options, planned by the library (ihsim_study.h's
    ih_plan; nothing runs): each run's folder under outdir, name, tags, --set list and inputs
    fingerprint, as the CLI names them (so a Python driver writes where the CLI would, and
    `ihsim batch --resume`/`--merge` take its folders). scenarios and suspensions are paths (no globs),
    in the order given (the CLI sorts --suspensions in its natural order U1..U4bar, C1..C18);
    vary={"section.key": [values]}; shard=(k, n) keeps every n-th run from the k-th.

        p = ihsim.Plan(["scenarios/bump.ini"], ["models/suspensions/C1.ini"], vary={"body.mass_kg": [6000, 7000]})
        [r["dir"] for r in p]          # out/batch/bump/C1__body.mass_kg=6000, ...
        p.done(0)                      # its folder holds this plan's result (what --resume reuses)
    """
    _free = "ih_plan_free"

    def __init__(self, scenarios, suspensions=None, set=None, vary=None, outdir="out/batch", shard=None):
        self._h = None
        if isinstance(scenarios, (str, os.PathLike)):
            scenarios = [scenarios]
        scenarios, suspensions = list(scenarios), list(suspensions or [])
        keys = list((vary or {}).keys())
        values = [[_assignments({k: v})[0].split("=", 1)[1] for v in (vary or {})[k]] for k in keys]  # as --set writes them
        self._keep = [_cstrings(scenarios, "a scenario path"), _cstrings(suspensions, "a suspension path"),
                      _cstrings(_assignments(set), "a set value"), [_cstrings(v, "a vary value") for v in values],
                      [_text(k, "a vary key") for k in keys]]
        vary_arr = (_abi.ih_plan_vary * max(1, len(keys)))(
            *[_abi.ih_plan_vary(ctypes.sizeof(_abi.ih_plan_vary), self._keep[4][i], self._keep[3][i], len(values[i]))
              for i in range(len(keys))])
        d = _lib.ih_plan_default_def()
        d.outdir = _text(outdir, "outdir")
        d.scenarios, d.nscenarios = self._keep[0], len(scenarios)
        d.suspensions, d.nsuspensions = self._keep[1], len(suspensions)
        d.sets, d.nsets = self._keep[2], len(_assignments(set))
        d.vary, d.nvary = vary_arr, len(keys)
        if shard is not None:
            k, n = int(shard[0]), int(shard[1])
            if not (-2**31 <= k < 2**31 and -2**31 <= n < 2**31):  # a C int: the library checks the range
                raise ValueError(f"shard={shard!r} (valid: 1 <= k <= n, n at most {2**31 - 1})")
            d.shard_k, d.shard_n = k, n
        self.total = _lib.ih_plan_size_sized(ctypes.byref(d), ctypes.sizeof(d))  # runs before sharding
        h = ctypes.c_void_p()
        _check(_lib.ih_plan_create_sized(ctypes.byref(d), ctypes.sizeof(d), ctypes.byref(h)))
        self._h = h
        self.scenario_names = [_lib.ih_plan_scenario_name(h, i).decode() for i in range(len(scenarios))]
        self.suspension_names = [_lib.ih_plan_suspension_name(h, i).decode() for i in range(len(suspensions))]
        self.runs = []
        for i in range(_lib.ih_plan_count(h)):
            r = _abi.ih_plan_run()
            _check(_lib.ih_plan_get_sized(h, i, ctypes.byref(r), ctypes.sizeof(r)))
            self.runs.append({"scenario": scenarios[r.scenario], "suspension": suspensions[r.suspension] if r.suspension >= 0 else None,
                              "values": {k: values[j][r.value[j]] for j, k in enumerate(keys)},
                              "scenario_name": r.scenario_name.decode(), "suspension_name": r.suspension_name.decode(),
                              "name": r.name.decode(), "dir": r.dir.decode(), "tags": r.tags.decode(),
                              "sets": [r.sets[k].decode() for k in range(r.nsets)], "fingerprint": r.fingerprint.decode()})

    def done(self, i):
        """True when run i's folder holds this plan's result (what `ihsim batch --resume` reuses)."""
        if not 0 <= i < len(self.runs):
            raise IndexError(i)
        if not self._h:
            raise ValueError("the plan is closed")
        return bool(_lib.ih_plan_run_done(self._h, i))

    def __len__(self):
        return len(self.runs)

    def __iter__(self):
        return iter(self.runs)

    def __getitem__(self, i):
        return self.runs[i]


class Linear(_Handle):
    """A model linearised at its trim: x' = A x + B u, y = C x + D u in deviations from x0, y0.

    A, B, C, D: numpy arrays (ready for scipy.signal.StateSpace(A, B, C, D) or control.ss);
    states, inputs, outputs: their names (unit suffixes); x0, y0: the operating point;
    road_class: 0 for the tangent, else the ISO 8608 class (1..8) of the equivalent linearisation.
    """
    _free = "ih_linear_free"

    def __init__(self, handle):
        L = handle.contents
        if L.size != ctypes.sizeof(_Linear):
            _lib.ih_linear_free(handle)
            raise Error(2, f"ih_linear is {L.size} bytes in the library, {ctypes.sizeof(_Linear)} in this package")
        self._h = handle
        nx, nu, ny = L.nx, L.nu, L.ny
        self.A, self.B = _matrix(L.A, nx, nx), _matrix(L.B, nx, nu)
        self.C, self.D = _matrix(L.C, ny, nx), _matrix(L.D, ny, nu)
        self.states, self.inputs, self.outputs = _names(L.state_names, nx), _names(L.input_names, nu), _names(L.output_names, ny)
        self.x0, self.y0 = _matrix(L.x0, 1, nx)[0], _matrix(L.y0, 1, ny)[0]
        self.road_class, self.iterations, self.handling = L.road_class, L.iterations, bool(L.handling)
        self.speed_mps, self.same_tracks = L.speed_mps, bool(L.same_tracks)

    def frf(self, inputs, outputs, f_Hz):
        """Magnitude (output units per input unit) and phase (deg) of outputs to inputs at f_Hz.

        inputs: one name (then arrays of shape (len(f_Hz), len(outputs))) or a list of names (shape
        (len(inputs), len(f_Hz), len(outputs))); names as ihsim frf --in (road_fl_m, both_m, road_m,
        force_z_N, ...). outputs: a name or a list of names of self.outputs.
        """
        one = isinstance(inputs, (str, bytes))
        ins = [inputs] if one else list(inputs)
        outs = [outputs] if isinstance(outputs, (str, bytes)) else list(outputs)
        f = np.ascontiguousarray(np.atleast_1d(np.asarray(f_Hz, dtype=float)))
        if f.ndim != 1:
            raise ValueError("f_Hz must be a number or a 1-D sequence of frequencies")
        mag = np.empty((len(ins), len(f), len(outs)))
        phase = np.empty_like(mag)
        arr = _cstrings(outs, "an output name")
        dp = ctypes.POINTER(ctypes.c_double)
        for k, name in enumerate(ins):
            m, p = np.empty(len(f) * len(outs)), np.empty(len(f) * len(outs))
            _check(_lib.ih_frf(self._h, _text(name, "an input name"), arr, len(outs), f.ctypes.data_as(dp), len(f),
                               m.ctypes.data_as(dp), p.ctypes.data_as(dp)))
            mag[k], phase[k] = m.reshape(len(f), len(outs)), p.reshape(len(f), len(outs))
        return (mag[0], phase[0]) if one else (mag, phase)

    def road_rms(self, road_class, outputs, nf=2000):
        """RMS of outputs to an ISO 8608 road of road_class at the scenario speed (ihsim frf --road-class)."""
        outs = [outputs] if isinstance(outputs, (str, bytes)) else list(outputs)
        rms = (ctypes.c_double * max(1, len(outs)))()
        _check(_lib.ih_road_rms(self._h, _road_class(road_class) or 0, _cstrings(outs, "an output name"), len(outs),
                                int(nf), rms, None))
        return dict(zip(outs, rms[:len(outs)]))

    def validity(self, model, travel_rms_m=None, fz_rms_N=None):
        """Where this linear model stops describing model (the Model it was made of), as `ihsim
        linearize` and `frf` warn (ih_linear_validity): a list of warnings, [] when none.
        travel_rms_m, fz_rms_N: None, or one value per wheel station (e.g. road_rms of
        defl_STATION_m and fz_STATION_N): a 3 x RMS stroke reaching a stop, a 3 x RMS tyre load
        above the static one."""
        n = len(model.definitions()["suspension"]["strut"])
        arrays = []
        for v, what in ((travel_rms_m, "travel_rms_m"), (fz_rms_N, "fz_rms_N")):
            if v is None:
                arrays.append(None)
                continue
            keep, ptr = _doubles(v, what, 1)
            if keep.size != n:
                raise ValueError(f"{what}: {keep.size} values (valid: one per wheel station, {n})")
            arrays.append((keep, ptr))
        text = _library_text(lambda buf: _lib.ih_linear_validity(self._h, model._handle(), *(a and a[1] for a in arrays), buf))
        return text.splitlines()

    def write(self, path, format="json"):
        """Write the linear model as `ihsim linearize -o PATH` does: format "json" or "octave"."""
        f = _libc.fopen(_text(path, "path"), b"w")
        if not f:
            raise Error(3, f"{os.fsdecode(path)}: cannot open for writing")
        try:
            _check(_lib.ih_linear_write(self._h, _text(format, "format"), f))
        finally:
            if _libc.fclose(f) != 0:
                raise Error(3, f"{os.fsdecode(path)}: cannot write")

    def __repr__(self):
        return f"<ihsim.Linear {len(self.states)} states, {len(self.inputs)} inputs, {len(self.outputs)} outputs>"


class Model(_Handle):
    """A scenario with its vehicle and suspension, loaded once (ih_model_load) and changed in place
    with set(); run, trim, linearize, frf, modes and props work on it as it is.

    A model is not to be changed (set) while another thread uses it; analyses and runs of one
    model may run in threads at once (the library releases the GIL in them).
    """
    _free = "ih_model_free"

    def __init__(self, scenario, set=None):
        sets = _assignments(set)
        arr = _cstrings(sets, "a set value")
        self._h = ctypes.c_void_p()
        self.scenario = os.fspath(scenario) if isinstance(scenario, os.PathLike) else scenario
        _check(_lib.ih_model_load(_text(scenario, "scenario"), arr, len(sets), ctypes.byref(self._h)))

    @classmethod
    def from_strings(cls, scenario_ini, vehicle_ini, suspension_ini, base_dir=None):
        """A model from INI texts (ih_model_load_strings): relative paths in them (tyre files, CSV
        profiles) resolve against base_dir (None: the current directory)."""
        self = cls.__new__(cls)
        self._h, self.scenario = ctypes.c_void_p(), "<text>"
        _check(_lib.ih_model_load_strings(_text(scenario_ini, "scenario text"), _text(vehicle_ini, "vehicle text"),
                                          _text(suspension_ini, "suspension text"),
                                          None if base_dir is None else _text(base_dir, "base_dir"), ctypes.byref(self._h)))
        return self

    @classmethod
    def from_defs(cls, scenario, vehicle, suspension):
        """A model from definitions (ih_model_create): each a dict (over the defaults, e.g. a changed
        copy of Model.definitions()), a loaded definition or a file's path. They pass the checks
        of a file (ihsim.Error naming section and key); set() works on the result."""
        self = cls.__new__(cls)
        self._h, self.scenario = ctypes.c_void_p(), "<definitions>"
        _check(_lib.ih_model_create(*_defs3(scenario, vehicle, suspension), ctypes.byref(self._h)))
        return self

    def _handle(self):
        if not self._h:
            raise ValueError("the model is closed")
        return self._h

    def set(self, key, value=None):
        """Change one key of the scenario's, vehicle's or suspension's file ("section.key", as --set).
        set("section.key=value") works too. On an error (ihsim.Error) the model is unchanged."""
        text = key if value is None else _assignments({key: value})[0]
        _check(_lib.ih_model_set(self._handle(), _text(text, "an assignment")))
        return self

    def definitions(self):
        """The model's scenario, vehicle and suspension as dicts (ih_model_scenario, _vehicle,
        _suspension), as loaded and changed by set(): {"scenario": ..., "vehicle": ..., "suspension": ...}."""
        h = self._handle()
        return {"scenario": _to_dict(_lib.ih_model_scenario(h).contents),
                "vehicle": _to_dict(_lib.ih_model_vehicle(h).contents),
                "suspension": _to_dict(_lib.ih_model_suspension(h).contents)}

    def fingerprint(self):
        """64-bit fingerprint of everything the model's results depend on."""
        return _lib.ih_model_fingerprint(self._handle())

    def sis(self):
        """A fishhook's SIS pre-run (ih_model_sis): the 0.3 g handwheel angle (deg) that sets its
        amplitude (6.5 x), from the process's cache or run and kept there; None if the model has none
        (not a handling fishhook, or [steer] amplitude_deg given)."""
        h = self._handle()
        if not _lib.ih_model_sis_key(h, None):
            return None
        v = ctypes.c_double()
        _check(_lib.ih_model_sis(h, None, ctypes.byref(v)))
        return v.value

    def run(self, outdir=None, stop=None, fsync=False):
        """Trim and integrate: a Result (as ihsim.run)."""
        return _run_model(self._handle(), outdir, stop, fsync)

    def trim(self):
        """The static equilibrium: {"states": {name: value}, "outputs": {name: value}} (SI units)."""
        out = _P(_Trim)()
        _check(_lib.ih_trim(self._handle(), ctypes.byref(out)))
        try:
            t = out.contents
            return {"states": dict(zip(_names(t.state_names, t.nx), t.x[:t.nx])),
                    "outputs": dict(zip(_names(t.output_names, t.ny), t.y[:t.ny]))}
        finally:
            _lib.ih_trim_free(out)

    def _naxle(self):
        return _lib.ih_model_vehicle(self._handle()).contents.naxle

    def compliance(self):
        """Static compliance of the trimmed ride model: (names, n x n numpy array), d q_i / d f_j
        (n = 7 for two axles: heave, roll, pitch and four wheel hops)."""
        names = ride_coordinates(self._naxle())
        c = (ctypes.c_double * (len(names) ** 2))()
        _check(_lib.ih_compliance(self._handle(), c, len(names)))
        return names, np.array(c[:], dtype=float).reshape(len(names), len(names))

    def linearize(self, road_class=None):
        """The linear model at the trim (ihsim linearize): an ihsim.Linear with numpy A, B, C, D and names.
        road_class "A".."H" (or 1..8): valves and pipes equivalent-linearised for that road."""
        out = _P(_Linear)()
        _check(_lib.ih_linearize(self._handle(), _road_class(road_class), ctypes.byref(out)))
        return Linear(out)

    def frf(self, inputs, outputs, f_Hz, road_class=None):
        """Frequency response (magnitude, phase in deg) of outputs to inputs at f_Hz: see Linear.frf."""
        lin = self.linearize(road_class)
        try:
            return lin.frf(inputs, outputs, f_Hz)
        finally:
            lin.close()

    def modes(self, road_class=None, fmax_Hz=30.0):
        """Oscillating modes of the ride model at the trim below fmax_Hz, by frequency: a list of dicts
        {name, f_Hz, zeta, eigenvalue (complex, 1/s), share {coordinate: kinetic energy share}, fluid}."""
        names = ride_coordinates(self._naxle())
        buf, n, share = (_Mode * 64)(), ctypes.c_int(0), (ctypes.c_double * (64 * len(names)))()
        _check(_lib.ih_modes(self._handle(), _road_class(road_class), float(fmax_Hz), buf, 64, ctypes.byref(n), share,
                             len(names)))
        return _modes_list(buf, n.value, names)

    def props(self):
        """Fixed-body properties of the suspension at design height (ihsim analyze): a dict."""
        p = _Props()
        _check(_lib.ih_props_sized(self._handle(), ctypes.byref(p), ctypes.sizeof(_Props)))
        return _props_dict(p)

    def critical_speed(self, lo_mps=None, hi_mps=None, resolution_mps=None, step_mps=None, criterion="lift",
                       outdir=None, wall_limit_s=None, on_run=None):
        """The lowest entrance speed (m/s) that meets criterion ("lift", "height", "rollover"), by the
        library's search (ih_critical_speed, as `ihsim sweep`; None: the library's defaults, 30..100
        km/h to 0.5 km/h; step_mps 0: lo, hi, then bisection as `ihsim batch --critical-speed`).
        on_run(speed_mps, met) after each run; a true return stops the search. A dict: state
        ("found", "met_at_lo", "not_met", "running" when stopped), stopped (0, 1 on_run, 2 wall limit),
        critical_mps (None unless found), below_mps, above_mps (None: none), amplitude_deg, runs."""
        name = "lift" if criterion == "load" else criterion
        if name not in _CRITERIA:
            raise ValueError(f"criterion {criterion!r} (valid: {', '.join(_CRITERIA)})")
        d = _lib.ih_critical_default_def()
        d.criterion = _CRITERIA[name]
        for field, value in (("lo_mps", lo_mps), ("hi_mps", hi_mps), ("resolution_mps", resolution_mps),
                             ("step_mps", step_mps), ("wall_limit_s", wall_limit_s)):
            if value is not None:
                setattr(d, field, float(value))
        keep = None
        if outdir is not None:
            keep = _text(outdir, "outdir")
            d.outdir = keep
        if on_run is not None:
            d.on_run = _CRITICAL_RUN_FN(lambda _user, r: 1 if on_run(r.contents.speed_mps, bool(r.contents.met)) else 0)
        out = _CriticalResult()
        _check(_lib.ih_critical_speed_sized(self._handle(), ctypes.byref(d), ctypes.byref(out), ctypes.sizeof(out)))
        del keep

        def num(v):
            return None if np.isnan(v) else v
        return {"state": _BRACKET_STATES[out.state], "stopped": out.stopped, "critical_mps": num(out.critical_mps),
                "below_mps": num(out.below_mps), "above_mps": num(out.above_mps),
                "amplitude_deg": num(out.amplitude_deg), "runs": out.runs}

    def __repr__(self):
        return f"<ihsim.Model {self.scenario}>"


# ---------------------------------------------------------------- definitions (ihsim.h)
# The definition structs as nested dicts, field by field in the header's order (names and units as
# in the header): strings as str, arrays as lists, the variable parts (struts, pipes, axles, bumps,
# steering tables, per-axle values) as lists whose length is their count (the count fields, such as
# nstrut, and the library's alloc are not in the dict). A dict given back is laid over the
# defaults: a partial dict changes only the fields it names; a list's entries are laid over their
# own defaults (a strut over ih_strut_default_def, an axle over ih_axle_default_def).

# pointer field -> its count field, per struct (python/tests/test_abi.py checks that every pointer
# field of a definition is here)
_COUNTS = {"ih_design_def": {"m_corner_kg": "naxle", "ts_m": "naxle"},
           "ih_suspension_def": {"strut": "nstrut", "pipe": "npipe", "bar_Nm_per_rad": "naxle"},
           "ih_vehicle_def": {"axle": "naxle"},
           "ih_road_def": {"bump": "nbump"},
           "ih_steer_def": {"table_t": "ntable", "table_deg": "ntable"}}
_ELEMENT_DEFAULT = {"ih_strut_def": "ih_strut_default_def", "ih_axle_def": "ih_axle_default_def"}
_HIDDEN = ("size", "alloc")


def _hidden(cls):
    counts = _COUNTS.get(cls.__name__, {})
    return set(_HIDDEN) | set(counts.values())


def _value(v):
    if isinstance(v, ctypes.Structure):
        return _to_dict(v)
    if isinstance(v, ctypes.Array):
        if v._type_ is ctypes.c_char:
            return v.value.decode(errors="replace")
        return [_value(x) for x in v]
    if isinstance(v, bytes):
        return v.decode(errors="replace")
    if v is None:
        return ""
    return v


def _to_dict(s):
    counts = _COUNTS.get(type(s).__name__, {})
    out = {}
    for name, _t in s._fields_:
        if name in _hidden(type(s)):
            continue
        if name in counts:
            n, ptr = getattr(s, counts[name]), getattr(s, name)
            out[name] = [_value(ptr[i]) for i in range(n)] if n > 0 and ptr else []
        else:
            out[name] = _value(getattr(s, name))
    return out


def _element(t, x, where):
    """One entry of a variable part: a number, or a dict laid over the entry's default."""
    if issubclass(t, ctypes.Structure):
        if not isinstance(x, dict):
            raise TypeError(f"{where}: a dict of its fields, not {type(x).__name__}")
        fn = _ELEMENT_DEFAULT.get(t.__name__)
        return _fill(getattr(_lib, fn)() if fn else t(), x, where + ".")
    try:
        return t(x).value
    except TypeError as e:
        raise TypeError(f"{where}: {e}") from None


def _fill_part(s, k, v, where):
    """Field k of s (a pointer with a count) from list v (or a numpy array): a ctypes array that s
    keeps alive."""
    if isinstance(v, np.ndarray):
        v = v.tolist()
    if not isinstance(v, (list, tuple)):
        raise TypeError(f"{where}{k}: a list, not {type(v).__name__}")
    t = dict(s._fields_)[k]._type_
    arr = (t * max(len(v), 1))(*[_element(t, x, f"{where}{k}[{i}]") for i, x in enumerate(v)])
    setattr(s, k, ctypes.cast(arr, ctypes.POINTER(t)) if v else None)
    if not hasattr(s, "_parts"):
        s._parts = {}
    s._parts[k] = arr
    setattr(s, _COUNTS[type(s).__name__][k], len(v))


def _fill(s, d, where):
    """Lay dict d over structure s (in place); unknown keys raise KeyError naming the path."""
    types = dict(s._fields_)
    counts = _COUNTS.get(type(s).__name__, {})
    hidden = _hidden(type(s))
    for k, v in d.items():
        if k not in types or k in hidden:
            raise KeyError(f"{where}{k}: no such field (valid: {', '.join(n for n, _ in s._fields_ if n not in hidden)})")
        cur, t = getattr(s, k), types[k]
        if k in counts:
            _fill_part(s, k, v, where)
        elif isinstance(cur, ctypes.Structure):
            if not isinstance(v, dict):
                raise TypeError(f"{where}{k}: a dict of its fields, not {type(v).__name__}")
            _fill(cur, v, f"{where}{k}.")
        elif issubclass(t, ctypes.Array) and t._type_ is ctypes.c_char:  # read back as bytes, not an array
            raw = _text(v, where + k)
            if len(raw) >= t._length_:
                raise ValueError(f"{where}{k}: at most {t._length_ - 1} bytes")
            setattr(s, k, raw)
        elif isinstance(cur, ctypes.Array):
            if not isinstance(v, (list, tuple)):
                raise TypeError(f"{where}{k}: a list of at most {len(cur)} entries, not {type(v).__name__}")
            if len(v) > len(cur):
                raise ValueError(f"{where}{k}: at most {len(cur)} entries")
            for i, x in enumerate(v):
                if isinstance(cur[i], ctypes.Structure):
                    if not isinstance(x, dict):
                        raise TypeError(f"{where}{k}[{i}]: a dict of its fields, not {type(x).__name__}")
                    _fill(cur[i], x, f"{where}{k}[{i}].")
                else:
                    cur[i] = x
        elif types[k] is ctypes.c_char_p:
            setattr(s, k, None if v is None else _text(v, where + k))
        else:
            try:
                setattr(s, k, v)
            except TypeError as e:
                raise TypeError(f"{where}{k}: {e}") from None
    given = {}
    for k in d:  # arrays that share one count (table_t and table_deg) come together, of one length
        if k in counts:
            given.setdefault(counts[k], {})[k] = len(d[k])
    for c, lens in given.items():
        both = [f for f, cc in counts.items() if cc == c]
        if len(both) > 1 and (len(lens) < len(both) or len(set(lens.values())) > 1):
            raise ValueError(f"{where}{', '.join(both)}: give all of them, of one length (now {lens})")
    return s


_DEF_KINDS = {"strut": (_abi.ih_strut_def, "ih_strut_default_def"),
              "axle": (_abi.ih_axle_def, "ih_axle_default_def"),
              "suspension": (_abi.ih_suspension_def, "ih_suspension_default_def"),
              "vehicle": (_abi.ih_vehicle_def, "ih_vehicle_default_def"),
              "scenario": (_abi.ih_scenario_def, "ih_scenario_default_def")}
_RELEASE = {"suspension": "ih_suspension_def_release", "vehicle": "ih_vehicle_def_release",
            "scenario": "ih_scenario_def_release"}


def default_def(kind):
    """The library's defaults of a definition (ih_..._default_def): kind "strut", "axle",
    "suspension", "vehicle" or "scenario"; a dict (docs/FILES.md gives each key's meaning and
    default). Variable parts are empty: give a vehicle its axles (default_def("axle") each) and a
    suspension one strut per wheel station (default_def("strut"))."""
    if kind not in _DEF_KINDS:
        raise ValueError(f"kind {kind!r} (valid: {', '.join(_DEF_KINDS)})")
    return _to_dict(getattr(_lib, _DEF_KINDS[kind][1])())


def _def_struct(kind, value):
    """A definition struct from a dict (over the defaults), a struct built here, or a file's path."""
    cls, fn = _DEF_KINDS[kind]
    if isinstance(value, cls):
        return value
    if not isinstance(value, dict):
        value = _load_def(kind, value)
    return _fill(getattr(_lib, fn)(), value, kind + ".")


def _owned_dict(kind, out):
    """The dict of a definition the library filled, its block released."""
    try:
        return _to_dict(out)
    finally:
        getattr(_lib, _RELEASE[kind])(ctypes.byref(out))


def _load_def(kind, path, set=None):
    cls = _DEF_KINDS[kind][0]
    out = cls()
    sets = _cstrings(_assignments(set), "a set value")
    n = len(_assignments(set))
    fn = {"vehicle": _lib.ih_vehicle_load_sized, "suspension": _lib.ih_suspension_load_sized,
          "scenario": _lib.ih_scenario_load_sized}[kind]
    _check(fn(_text(path, kind), sets, n, ctypes.byref(out), ctypes.sizeof(out)))
    return _owned_dict(kind, out)


def load_vehicle(path, set=None):
    """A vehicle file, validated, as a dict (ih_vehicle_load; set={"section.key": value} as --set)."""
    return _load_def("vehicle", path, set)


def load_suspension(path, set=None):
    """A suspension file, validated, as a dict (ih_suspension_load)."""
    return _load_def("suspension", path, set)


def load_scenario(path, set=None):
    """A scenario file, validated, as a dict (ih_scenario_load; the files it names are not read)."""
    return _load_def("scenario", path, set)


def load_design(path):
    """A design input of `ihsim size` (strut types, pipes, [design] targets) as a dict."""
    out = _abi.ih_suspension_def()
    _check(_lib.ih_suspension_load_design_sized(_text(path, "design"), ctypes.byref(out), ctypes.sizeof(out)))
    return _owned_dict("suspension", out)


def size(design):
    """Size a design input (a path or load_design's dict) as `ihsim size`: (suspension dict, report)."""
    if not isinstance(design, dict):
        design = load_design(design)
    d = _fill(_lib.ih_suspension_default_def(), design, "design.")
    out, report = _abi.ih_suspension_def(), ctypes.create_string_buffer(4096)
    _check(_lib.ih_size(ctypes.byref(d), ctypes.byref(out), report, len(report)))
    return _owned_dict("suspension", out), report.value.decode(errors="replace")


def _props_dict(p):
    out = _to_dict(p)
    out["feasible"] = bool(p.feasible)
    out["vpi_scale"] = dict(zip(("bounce", "roll", "pitch", "warp"), p.vpi_scale[:]))
    # any axle count: the arrays cut to the vehicle's modes and axles, and {mode name: stiffness}
    for key in ("mode_name", "k_mode"):
        out[key] = out[key][:p.nmode]
    for key in ("k_bounce_axle_N_per_m", "k_roll_axle_Nm_per_rad", "f_bounce_axle_Hz", "damping_bounce_crack_axle_N",
                "damping_bounce_open_axle_N"):
        out[key] = out[key][:p.naxle]
    out["modes"] = dict(zip(out["mode_name"], out["k_mode"]))
    return out


def suspension_props(suspension, vehicle=None):
    """Fixed-body properties of a suspension (path, dict or loaded) with a vehicle's geometry (None:
    the suspension's [design]) as `ihsim analyze SUSPENSION`: a dict (ih_suspension_props_of)."""
    s = _def_struct("suspension", suspension)
    v = None if vehicle is None else ctypes.byref(_def_struct("vehicle", vehicle))
    p = _Props()
    _check(_lib.ih_suspension_props_sized(ctypes.byref(s), v, ctypes.byref(p), ctypes.sizeof(p)))
    return _props_dict(p)


def mode_stiffness(suspension, vehicle, mode, x_m):
    """Stiffness of one mode ("bounce", "roll", "pitch", "warp") at strut amplitude x_m (m) as `ihsim
    props --defl`: (front, rear, total) in N/m per axle (bounce) or N m/rad."""
    k = (ctypes.c_double * 3)()
    v = None if vehicle is None else ctypes.byref(_def_struct("vehicle", vehicle))
    _check(_lib.ih_mode_stiffness(ctypes.byref(_def_struct("suspension", suspension)), v, _text(mode, "mode"),
                                  float(x_m), k))
    return tuple(k)


def _defs3(scenario, vehicle, suspension):
    return (ctypes.byref(_def_struct("scenario", scenario)), ctypes.byref(_def_struct("vehicle", vehicle)),
            ctypes.byref(_def_struct("suspension", suspension)))


def compliance_of(scenario, vehicle, suspension):
    """Static compliance from definitions (dicts, loaded structs or paths; ih_compliance_of_defs):
    (names, 7 x 7 numpy array) as Model.compliance."""
    defs = _defs3(scenario, vehicle, suspension)
    names = ride_coordinates(defs[1]._obj.naxle)
    c = (ctypes.c_double * max(len(names) ** 2, 1))()
    _check(_lib.ih_compliance_of_defs(*defs, c, len(names)))
    return names, np.array(c[:len(names) ** 2], dtype=float).reshape(len(names), len(names))


def _modes_list(buf, n, names):
    return [{"name": m.name.decode(), "f_Hz": m.f_Hz, "zeta": m.zeta, "eigenvalue": complex(m.re, m.im),
             "share": dict(zip(names, m.share[:len(names)])), "fluid": m.fluid} for m in buf[:n]]


def modes_of(scenario, vehicle, suspension, road_class=None, fmax_Hz=30.0):
    """Ride modes from definitions (ih_modes_of_defs): as Model.modes."""
    defs = _defs3(scenario, vehicle, suspension)
    names = ride_coordinates(defs[1]._obj.naxle)
    buf, n, share = (_Mode * 64)(), ctypes.c_int(0), (ctypes.c_double * max(64 * len(names), 1))()
    _check(_lib.ih_modes_of_defs(*defs, _road_class(road_class), float(fmax_Hz), buf, 64, ctypes.byref(n), share, len(names)))
    return _modes_list(buf, n.value, names)


def run_scenario(scenario, outdir, set=None):
    """Run a scenario file into outdir (trace.csv, summary.json) through ih_run: the summary as a
    dict of summary.json's content. Raises ihsim.Error (a solver failure keeps the trace up to it)."""
    d = _lib.ih_run_default_def()
    sets = _assignments(set)
    arr = _cstrings(sets, "a set value")
    d.scenario_path, d.outdir = _text(scenario, "scenario"), _text(outdir, "outdir")
    d.overrides, d.noverride = ctypes.cast(arr, _P(ctypes.c_char_p)), len(sets)
    s = _abi.ih_summary()
    s.size = ctypes.sizeof(s)
    status = _lib.ih_run(ctypes.byref(d), ctypes.byref(s))
    path = os.path.join(os.fsdecode(d.outdir), "summary.json")
    summary = _to_dict(s)
    if os.path.exists(path):
        with open(path) as f:
            summary = json.load(f)
    if status != IH_OK:
        err = Error(status, _lib.ih_last_error().decode(errors="replace"))
        err.summary = summary
        raise err
    return summary


_TO_INI = {"scenario": "ih_scenario_to_ini", "vehicle": "ih_vehicle_to_ini", "suspension": "ih_suspension_to_ini"}


def to_ini(kind, definition):
    """A definition (dict, loaded or path) as the INI text its loader reads back to the same
    definition (ih_scenario_to_ini, ih_vehicle_to_ini, ih_suspension_to_ini): kind "scenario",
    "vehicle" or "suspension". Write it to a file to use it with the CLI."""
    if kind not in _TO_INI:
        raise ValueError(f"kind {kind!r} (valid: {', '.join(_TO_INI)})")
    text = ctypes.c_char_p()
    _check(getattr(_lib, _TO_INI[kind])(ctypes.byref(_def_struct(kind, definition)), ctypes.byref(text)))
    try:
        return text.value.decode()
    finally:
        _lib.ih_free(ctypes.cast(text, ctypes.c_void_p))


class Bracket:
    """A threshold search the caller drives (ih_bracket, include/ihsim/ihsim_study.h): the lowest x
    in [lo, hi] that meets a yes/no criterion, assuming it stays met above. Scan lo, lo + step, ...
    (step 0: lo then hi) to the first point met, then bisect until above - below <= resolution.

        b = ihsim.Bracket(30, 60, resolution=0.25)
        while (x := b.next()) is not None:
            b.report(x, criterion_met_at(x))
        b.state, b.below, b.above      # "found", the highest point not met, the lowest met
    """

    def __init__(self, lo, hi, resolution, step=0.0):
        self._b = _abi.ih_bracket()
        _check(_lib.ih_bracket_init_sized(ctypes.byref(self._b), ctypes.sizeof(self._b), float(lo), float(hi), float(step),
                                          float(resolution)))

    def next(self):
        """The next point to try, or None when the search has ended."""
        x = ctypes.c_double()
        return x.value if _lib.ih_bracket_next(ctypes.byref(self._b), ctypes.byref(x)) else None

    def report(self, x, met):
        """Report the point next() gave (the same float) as met or not; ihsim.Error otherwise."""
        _check(_lib.ih_bracket_report(ctypes.byref(self._b), float(x), 1 if met else 0))

    @property
    def state(self):
        return _BRACKET_STATES[self._b.state]

    @property
    def below(self):
        return self._b.below

    @property
    def above(self):
        return self._b.above

    @property
    def runs(self):
        return self._b.runs

    def max_runs(self):
        """The points a search of these bounds takes at most."""
        return _lib.ih_bracket_max_runs(ctypes.byref(self._b))


# ---------------------------------------------------------------- definitions as files (ihsim_io.h)

def load_suspension_text(text, name="(text)"):
    """A suspension file held in a str, loaded and checked as load_suspension does a file
    (ih_suspension_load_text; name stands for the file in messages, relative paths resolve beside it)."""
    out = _abi.ih_suspension_def()
    _check(_lib.ih_suspension_load_text_sized(_text(name, "name"), _text(text, "text"), ctypes.byref(out), ctypes.sizeof(out)))
    return _to_dict(out)


def suspension_file_text(suspension, comment=None):
    """A suspension (dict, loaded or path) as the INI file `ihsim size` writes (ih_suspension_write),
    after the comment lines (each starting with ';')."""
    s = _def_struct("suspension", suspension)
    c = None if comment is None else _text(comment, "comment")
    return _written_text(lambda f: _lib.ih_suspension_write(f, ctypes.byref(s), c))


def key_reference():
    """The Markdown reference of every section and key of the three file kinds, as `ihsim keys`
    prints it before the metrics (ih_write_key_reference)."""
    return _written_text(_lib.ih_write_key_reference)


def manifest_ok(folder, name=None):
    """True if folder's MANIFEST is complete and every file it lists has its size (and lists name
    when given): a complete set of outputs (ih_manifest_ok)."""
    return bool(_lib.ih_manifest_ok(_text(folder, "folder"), None if name is None else _text(name, "name")))


_MANIFEST_STATES = {_abi.IH_MANIFEST_OK: "ok", _abi.IH_MANIFEST_UNLISTED: "unlisted", _abi.IH_MANIFEST_BAD: "bad"}


def manifest_verify(folder, name):
    """One file of folder against its MANIFEST by size and hash (ih_manifest_verify): ("ok", ""),
    ("unlisted", "") or ("bad", why)."""
    why = ctypes.create_string_buffer(256)
    v = _lib.ih_manifest_verify(_text(folder, "folder"), _text(name, "name"), why, len(why))
    return _MANIFEST_STATES[v], why.value.decode(errors="replace") if v == _abi.IH_MANIFEST_BAD else ""


# ---------------------------------------------------------------- a suspension on its design geometry

_BODY_MODES = {"bounce": _abi.IH_BODY_BOUNCE, "roll": _abi.IH_BODY_ROLL, "pitch": _abi.IH_BODY_PITCH,
               "warp": _abi.IH_BODY_WARP}


def _body_mode(mode):
    if mode not in _BODY_MODES:
        raise ValueError(f"mode {mode!r} (valid: {', '.join(_BODY_MODES)})")
    return _BODY_MODES[mode]


class FixedBody(_Handle):
    """A suspension's quasi-static fluid network on its design geometry (ih_fixed_body_*), as `ihsim
    analyze` and `ihsim props` use it: static groups, ports, and the stiffness and damping of the
    body modes at one amplitude or speed. suspension and vehicle: dicts, loaded or paths (vehicle
    None: the suspension's [design] geometry, if any)."""
    _free = "ih_fixed_body_free"

    def __init__(self, suspension, vehicle=None):
        self._h = None
        s = _def_struct("suspension", suspension)
        v = None if vehicle is None else _def_struct("vehicle", vehicle)
        self._defs = (s, v)  # valid while the body lives (ih_fixed_body_create)
        h = ctypes.c_void_p()
        _check(_lib.ih_fixed_body_create(ctypes.byref(s), None if v is None else ctypes.byref(v), ctypes.byref(h)))
        self._h = h

    @property
    def has_geometry(self):
        """True when masses and levers are known (from the vehicle or the [design])."""
        return bool(_lib.ih_fixed_body_has_geometry(self._h))

    @property
    def dof(self):
        """The static groups of the network (its DOF)."""
        return _lib.ih_fixed_body_groups(self._h)

    @property
    def edges(self):
        """The network's edges (valves, orifices, pipes)."""
        return _lib.ih_fixed_body_edges(self._h)

    @property
    def static_groups(self):
        """The node names of each static group, as analyze's static_groups."""
        groups = [[] for _ in range(self.dof)]
        g = ctypes.c_int()
        for i in range(_lib.ih_fixed_body_nodes(self._h)):
            name = _lib.ih_fixed_body_node(self._h, i, ctypes.byref(g))
            groups[g.value].append(name.decode())
        return groups

    @property
    def port3_piped(self):
        """Whether port 3 of each strut is piped: {"fl": bool, ...} ("1l" ... for three or more axles)."""
        return {c: bool(_lib.ih_fixed_body_port3_piped(self._h, i)) for i, c in enumerate(corner_names(self.axles))}

    @property
    def axles(self):
        """The suspension's axles (two struts each)."""
        return _lib.ih_fixed_body_axles(self._h)

    @property
    def mode_names(self):
        """The fixed-body modes, 2 per axle (ih_fixed_body_mode_name): bounce, roll, pitch, then warp
        (two axles) or twist1, bend2, twist2, ... (docs/ANALYSIS.md "Any number of axles")."""
        return [_lib.ih_fixed_body_mode_name(self._h, i).decode() for i in range(_lib.ih_fixed_body_mode_count(self._h))]

    def _mode(self, mode):
        names = self.mode_names
        if mode not in names:
            raise ValueError(f"mode {mode!r} (valid: {', '.join(names)})")
        return names.index(mode)

    def mode_shape(self, mode):
        """A mode's strut deflections per unit amplitude, one per station (ih_fixed_body_mode_shape)."""
        d = (ctypes.c_double * (2 * self.axles))()
        _check(_lib.ih_fixed_body_mode_shape(self._h, self._mode(mode), d))
        return list(d)

    def mode_stiffness(self, mode, x_m=0.0):
        """Any axle count: a mode's stiffness at strut amplitude x_m (m) as a row of `ihsim props
        --defl`: {k_axle (per axle, NaN for articulations), k_total, k_fixed (articulations of 3+ axles:
        the body held)}; units as ih_props's k_mode."""
        ka, kt, kf = (ctypes.c_double * self.axles)(), ctypes.c_double(), ctypes.c_double()
        _check(_lib.ih_fixed_body_mode_stiffness(self._h, self._mode(mode), float(x_m), ka, ctypes.byref(kt), ctypes.byref(kf)))
        return {"k_axle": list(ka), "k_total": kt.value, "k_fixed": kf.value}

    def mode_damping(self, mode, v_mps):
        """Any axle count: a mode's dissipative force at strut speed v_mps (m/s) as a row of `ihsim
        props --vel`: {f_axle (bounce N, roll N m per axle, else NaN), f_total}."""
        fa, ft = (ctypes.c_double * self.axles)(), ctypes.c_double()
        _check(_lib.ih_fixed_body_mode_damping(self._h, self._mode(mode), float(v_mps), fa, ctypes.byref(ft)))
        return {"f_axle": list(fa), "f_total": ft.value}

    def stiffness(self, mode, x_m=0.0):
        """Stiffness of a mode ("bounce", "roll", "pitch", "warp") at strut amplitude x_m (m) as a row
        of `ihsim props --defl`: {k_front, k_rear, k_total, k_series, rsdr} (N/m per axle for bounce,
        N m/rad otherwise; NaN where it does not apply)."""
        k = _abi.ih_body_stiffness()
        _check(_lib.ih_fixed_body_stiffness_sized(self._h, _body_mode(mode), float(x_m), ctypes.byref(k), ctypes.sizeof(k)))
        return _to_dict(k)

    def damping(self, mode, v_mps):
        """Dissipative force or moment of a mode at strut speed v_mps (m/s) as a row of `ihsim props
        --vel`: (front, rear) per axle (N or N m; pitch: the moment first, then NaN)."""
        d = (ctypes.c_double * 2)()
        _check(_lib.ih_fixed_body_damping(self._h, _body_mode(mode), float(v_mps), d))
        return (d[0], d[1])



def suspension_vary(suspension, spec):
    """The suspension (dict, loaded or path) changed as `ihsim analyze --vary SPEC` does, e.g.
    "fl.A3,fr.A3=+20%" (load capacity and static pressures kept): a dict (ih_suspension_vary)."""
    if isinstance(suspension, _abi.ih_suspension_def):  # the caller's struct is not changed
        suspension = _to_dict(suspension)
    s = _def_struct("suspension", suspension)  # a struct of its own, its parts kept alive by it
    _check(_lib.ih_suspension_vary(ctypes.byref(s), _text(spec, "spec")))
    return _to_dict(s)


def vpi(bounce, roll, pitch, warp):
    """The vehicle property index of the paper's Eq. 1 from the four 1..5 scales (lower is better)."""
    return _lib.ih_vpi(float(bounce), float(roll), float(pitch), float(warp))


# ---------------------------------------------------------------- synthesis of interconnections

def _row_dict(r):
    out = _to_dict(r)
    out["feasible"] = bool(r.feasible)
    return out


class Synth(_Handle):
    """The synthesis of `ihsim synth` (ih_synth_*): the space of interconnections of four struts, the
    plan (types: type strings such as "ABBA", max_pipes), and the evaluation of one wiring against the
    design template (a path of models/designs/ or load_design's dict) with the vehicle's tyres and
    unsprung masses for the load cases."""
    _free = "ih_synth_free"

    def __init__(self, design, vehicle=None, load_cases=True, types=None, max_pipes=-1):
        self._h = None
        d = _abi.ih_suspension_def()
        if isinstance(design, dict):
            d = _fill(_lib.ih_suspension_default_def(), design, "design.")
        else:
            _check(_lib.ih_suspension_load_design_sized(_text(design, "design"), ctypes.byref(d), ctypes.sizeof(d)))
        self._design = d
        self._vehicle = None if vehicle is None else _def_struct("vehicle", vehicle)
        types = [] if types is None else list(types)
        self._types = _cstrings(types, "a type string")
        sdef = _lib.ih_synth_default_def()
        sdef.design = ctypes.pointer(self._design)
        if self._vehicle is not None:
            sdef.vehicle = ctypes.pointer(self._vehicle)
        sdef.load_cases = 1 if load_cases else 0
        sdef.types = self._types if types else None
        sdef.ntypes = len(types)
        sdef.max_pipes = int(max_pipes)
        h = ctypes.c_void_p()
        _check(_lib.ih_synth_create(ctypes.byref(sdef), ctypes.byref(h)))
        self._h = h

    columns = property(lambda self: _lib.ih_synth_row_columns().decode().split(","),
                       doc="The columns of a chunk file's rows (units in the names), as the catalogue begins.")

    @property
    def space_size(self):
        """The number of wirings of the whole space (indices 0 .. space_size - 1)."""
        return _lib.ih_synth_space_size(self._h)

    def in_plan(self, index):
        """True if wiring index is one the plan evaluates (its types and pipes, canonical)."""
        return bool(_lib.ih_synth_in_plan(self._h, int(index)))

    def range_in_plan(self, lo, hi):
        """False if the indices lo .. hi - 1 hold no wiring of the plan's types."""
        return bool(_lib.ih_synth_range_in_plan(self._h, int(lo), int(hi)))

    def evaluate(self, index):
        """Wiring index evaluated (a row of synth's catalogue) as a dict."""
        r = _abi.ih_synth_row()
        _check(_lib.ih_synth_evaluate_sized(self._h, int(index), ctypes.byref(r), ctypes.sizeof(r)))
        return _row_dict(r)

    def evaluate_wiring(self, wiring):
        """A wiring given by its string evaluated, as `ihsim synth --show`: (row dict, the sized
        suspension as a dict, or None when the wiring is not feasible)."""
        r, s = _abi.ih_synth_row(), _abi.ih_suspension_def()
        _check(_lib.ih_synth_evaluate_wiring_sized(self._h, _text(wiring, "wiring"), ctypes.byref(r), ctypes.sizeof(r),
                                                   ctypes.byref(s)))
        return _row_dict(r), _to_dict(s) if r.feasible else None



def wiring_canonical(wiring):
    """The canonical string of a wiring's mirror pair and whether wiring is it: (str, bool)."""
    out, canon = ctypes.create_string_buffer(_abi.IH_WIRING_LEN), ctypes.c_int()
    _check(_lib.ih_wiring_canonical(_text(wiring, "wiring"), out, len(out), ctypes.byref(canon)))
    return out.value.decode(), bool(canon.value)


def wiring_of_suspension(suspension):
    """The canonical wiring string of a suspension or design (dict, loaded, or a suspension path)."""
    out = ctypes.create_string_buffer(_abi.IH_WIRING_LEN)
    _check(_lib.ih_wiring_of_suspension(ctypes.byref(_def_struct("suspension", suspension)), out, len(out)))
    return out.value.decode()


def _type_key(t):
    """A type string as the plan files it: upper case, the smaller of it and its mirror's (as --types)."""
    u = str(t).upper()
    if len(u) != 4 or u.strip("AB"):
        raise Error(IH_ERR_INPUT, f"synth: types '{t}': four letters A or B (fl fr rl rr)")
    return min(u, u[1] + u[0] + u[3] + u[2])


def _map_threads(fn, items, jobs):
    """fn over items in jobs threads (the library releases the GIL), in order; the first error raised."""
    items = list(items)
    if int(jobs) < 1:
        raise ValueError(f"jobs={jobs!r} (valid: at least 1)")
    with ThreadPoolExecutor(max_workers=int(jobs)) as pool:
        return list(pool.map(fn, items))


def _locked(outdir, name=None, prefix=""):
    """Take outdir's lock as the CLI does (ih_dir_lock; name: a lock of its own): the descriptor;
    ihsim.Error (IH_ERR_IO, prefix and the library's message naming the holder) when it is held."""
    out = _text(outdir, "outdir")
    fd = _lib.ih_dir_lock_named(out, name.encode()) if name else _lib.ih_dir_lock(out)
    if fd < 0:
        raise Error(_abi.IH_ERR_IO, prefix + _lib.ih_last_error().decode(errors="replace"))
    return fd


def _synth_chunks(files, shard, jobs):
    """The missing chunks of this shard written (ih_synth_chunk_write) in jobs threads: their count."""
    k, n = shard if shard is not None else (0, 0)
    todo = [c for c in range(_lib.ih_synth_chunk_count(files)) if _lib.ih_synth_chunk_in_shard(c, k, n)
            and _lib.ih_synth_chunk_in_plan(files, c) and not _lib.ih_synth_chunk_done(files, c)]
    if todo:  # the chunks' folder, and the temporaries of killed runs removed, as the CLI does
        parts = _lib.ih_synth_files_parts_dir(files)
        os.makedirs(parts, exist_ok=True)
        _lib.ih_dir_recover(parts)
    _map_threads(lambda c: _check(_lib.ih_synth_chunk_write(files, c)), todo, jobs)
    return len(todo)


def synth(types=None, max_pipes=-1, design="models/designs/C1.ini", vehicle="models/vehicles/truck_2axle.ini",
          load_cases=True, shard=None, merge=False, top=10, weights=(0.3, 0.5, 0.1, 0.1), jobs=None, outdir="out/synth"):
    """`ihsim synth` in this process (ih_synth_files): the plan's chunk files under
    outdir/parts/PLAN/ (jobs threads; default the processor count), then catalogue.csv, pareto.csv,
    summary.md and top/ as the CLI writes them, byte for byte. types: type strings such as "BBBB"
    (each filed under the smaller of it and its mirror's); shard=(k, n) writes every n-th chunk
    from the k-th and no catalogue; merge=True only builds the catalogue of chunks on disk (any
    mix of CLI and Python shards of one plan). Finished chunks are kept, so a rerun resumes.

    Returns a dict: outdir, plan_id, chunks (written now), and after the catalogue step
    configurations, feasible, pareto, top and catalogue (catalogue.csv as a pandas DataFrame,
    or a dict of lists without pandas). Bad input raises Error with the library's message."""
    if shard is not None and merge:
        raise Error(IH_ERR_INPUT, "synth: shard with merge: a shard computes its chunks, merge builds the outputs of all")
    if shard is not None:
        shard = (int(shard[0]), int(shard[1]))
        if not 1 <= shard[0] <= shard[1] <= 100000:
            raise Error(IH_ERR_INPUT, f"synth: shard {shard[0]}/{shard[1]} (valid: K/N with 1 <= K <= N <= 100000)")
    types = sorted({_type_key(t) for t in (types or [])})
    jobs = jobs or os.cpu_count() or 1
    fd_ = _lib.ih_synth_files_default_def()
    keep = [_text(outdir, "outdir"), _text(design, "design"), _text(vehicle, "vehicle")]
    fd_.outdir, fd_.design_path, fd_.vehicle_path = keep
    fd_.top = int(top)
    if len(weights) != 4:
        raise ValueError(f"weights: {len(weights)} values (valid: four, bounce roll pitch warp)")
    for i, w in enumerate(weights):
        fd_.weight[i] = float(w)
    with Synth(design, vehicle=vehicle, load_cases=load_cases, types=types, max_pipes=max_pipes) as syn:
        files = ctypes.c_void_p()
        _check(_lib.ih_synth_files_create(syn._h, ctypes.byref(fd_), ctypes.byref(files)))
        lock = -1
        try:
            lock = _locked(outdir, f".ihsim.shard{shard[0]}-{shard[1]}.lock" if shard else None)
            out = {"outdir": os.fspath(outdir), "plan_id": _lib.ih_synth_files_plan_id(files).decode(),
                   "chunks": 0 if merge else _synth_chunks(files, shard, jobs)}
            if shard is None:
                info = _abi.ih_synth_catalogue_info()
                _check(_lib.ih_synth_catalogue_sized(files, ctypes.byref(info), ctypes.sizeof(info)))
                out.update(configurations=info.configurations, feasible=info.feasible, pareto=info.pareto, top=info.top,
                           catalogue=_csv_file(os.path.join(outdir, "catalogue.csv")))
            return out
        finally:
            _lib.ih_dir_unlock(lock)
            _lib.ih_synth_files_free(files)


_SWEEP_TAKE_FN = _abi.FUNCTIONS["ih_sweep_take"][1][1]
_SWEEP_COLUMNS = ("dir", "speed_kmh", "two_wheel_lift", "two_wheel_lift_height", "ltr_max", "roll_max_deg", "ay_max_mps2",
                  "rollover", "status")


def _sweep_rounds(h, jobs, taken):
    """Every round of sweep h: its points run in jobs threads (ih_sweep_run), reported, taken."""
    def one(i):
        p = _abi.ih_sweep_point()
        _check(_lib.ih_sweep_run_sized(h, i, ctypes.byref(p), ctypes.sizeof(p)))
        return p

    def on_take(_user, p, lift):
        m, folder = p.contents.summary, ctypes.create_string_buffer(4096)
        _check(_lib.ih_sweep_point_dir(h, p.contents.speed_kmh, folder, len(folder)))
        taken.append((folder.value.decode(), p.contents.speed_kmh, m.two_wheel_lift, m.two_wheel_lift_height, m.ltr_max, m.roll_max_deg,
                      m.ay_max_mps2, m.rollover, "ok" if p.contents.status == IH_OK else "solver_failure"))

    cb = _SWEEP_TAKE_FN(on_take)
    while True:
        n = _lib.ih_sweep_round(h)
        if n == 0:
            return
        for i, p in enumerate(_map_threads(one, range(n), jobs)):
            _check(_lib.ih_sweep_report(h, i, ctypes.byref(p)))
        _check(_lib.ih_sweep_take(h, cb, None))


def evaluate_rank(outdir, scenarios, runs):
    """synth --evaluate's ranking (ih_synth_evaluate_rank): outdir/evaluate/ranking.md and
    ranking.csv from the runs batch wrote to outdir/evaluate/SCENARIO/RUN/ (scenarios, runs: folder
    names, or one name; e.g. ihsim.batch(scenarios, top files and paper designs, outdir=outdir +
    "/evaluate")), each run's static score and rank from outdir/catalogue.csv. Returns ranking.csv's
    rows (a DataFrame with pandas, else a dict of lists); bad input raises Error with the library's
    message."""
    one = (str, bytes, os.PathLike)  # one name, not its characters
    scenarios = [scenarios] if isinstance(scenarios, one) else list(scenarios)
    runs = [runs] if isinstance(runs, one) else list(runs)
    sc, ru = _cstrings(scenarios, "scenarios"), _cstrings(runs, "runs")
    _check(_lib.ih_synth_evaluate_rank(_text(outdir, "outdir"), sc, len(scenarios), ru, len(runs), None))
    return _csv_file(os.path.join(os.fspath(outdir), "evaluate", "ranking.csv"), "wiring")


def sweep(scenario, speed=(30, 100, 5), resolution=0.5, criterion="load", set=None, jobs=1, outdir="out/sweep"):
    """`ihsim sweep` in this process (ih_sweep): the lowest entrance speed (km/h) of a handling
    scenario that lifts both wheels of one side ("load") or by lift_height_m ("height"), a scan
    speed=(MIN, MAX, STEP) then bisection to resolution; each round's points run in jobs threads.
    Writes the CLI's folders: outdir/vNNN.NN per run and outdir/sweep.csv with its MANIFEST.

    Returns a dict: state ("found", "met_at_lo", "not_met"), critical_kmh (None unless found),
    below_kmh, above_kmh (None: none), and runs (each taken run's folder, then sweep.csv's columns,
    as a pandas DataFrame, or a dict of lists without pandas). Bad input raises Error with the library's message."""
    crit = {"load": _abi.IH_CRITERION_LIFT, "height": _abi.IH_CRITERION_LIFT_HEIGHT}
    if criterion not in crit:
        raise ValueError(f"criterion {criterion!r} (valid: load, height)")
    sets = _assignments(set)
    keep = [_text(scenario, "scenario"), _text(outdir, "outdir"), _cstrings(sets, "a set value")]
    d = _lib.ih_sweep_default_def()
    d.scenario, d.outdir, d.sets, d.nsets = keep[0], keep[1], keep[2], len(sets)
    d.lo_kmh, d.hi_kmh, d.step_kmh = (float(x) for x in speed)
    d.resolution_kmh, d.criterion, d.jobs = float(resolution), crit[criterion], int(jobs)
    h = ctypes.c_void_p()
    _check(_lib.ih_sweep_create(ctypes.byref(d), ctypes.byref(h)))
    taken = []
    try:
        _sweep_rounds(h, jobs, taken)
        r = _abi.ih_sweep_result()
        _check(_lib.ih_sweep_result_sized(h, ctypes.byref(r), ctypes.sizeof(r)))
        if r.state == _abi.IH_BRACKET_RUNNING:
            raise Error(3, _lib.ih_last_error().decode(errors="replace"))
        _check(_lib.ih_sweep_finish(h))
    finally:
        _lib.ih_sweep_free(h)
    cols = {c: [t[i] for t in taken] for i, c in enumerate(_SWEEP_COLUMNS)}
    try:
        import pandas as pd
        cols = pd.DataFrame(cols)
    except ImportError:
        pass
    num = (lambda x: None if math.isnan(x) else x)
    return {"state": _BRACKET_STATES[r.state], "critical_kmh": num(r.above_kmh) if r.state == _abi.IH_BRACKET_FOUND else None,
            "below_kmh": num(r.below_kmh), "above_kmh": num(r.above_kmh), "runs": cols}
