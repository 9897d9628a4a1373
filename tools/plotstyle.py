"""The style the ihsim plot tools share (tools/plot_*; installed beside them in share/ihsim/tools):
units and readable names from one column and metric table (the suffix names the unit, as in every
ihsim output), a palette that keeps any number of series apart (13 colours, solid, then one dash pattern
per further 13), legends outside the axes (in columns below the plot beyond 10 series), natural order of run names (U1..U4, then C1, C2, ..., C10, not C1,
C10, C11), and two y axes whose zeros line up."""
import re

# longest suffix first: "_Nm_per_rad" before "_rad", "_radps2" before "_radps"
UNITS = [("_Nm_per_rad", "N m/rad"), ("_N_per_m", "N/m"), ("_mps1p75", "m/s^1.75"), ("_radps2", "rad/s^2"),
         ("_mps2", "m/s^2"), ("_m3ps", "m^3/s"), ("_radps", "rad/s"), ("_dps", "deg/s"), ("_mps", "m/s"),
         ("_deg", "deg"), ("_rad", "rad"), ("_Hz", "Hz"), ("_Nm", "N m"), ("_Pa", "Pa"), ("_m3", "m^3"), ("_N", "N"),
         ("_m", "m"), ("_s", "s")]

# readable names with the sign conventions of the trace and the summary (README, Outputs)
NAMES = {"t_s": "time", "z_m": "body heave from trim (up +)", "roll_deg": "body roll (left side up +)",
         "pitch_deg": "body pitch (nose down +)", "az_mps2": "body vertical acceleration (up +)",
         "roll_acc_radps2": "body roll acceleration", "pitch_acc_radps2": "body pitch acceleration",
         "ay_mps2": "lateral acceleration (left +)", "ax_mps2": "longitudinal acceleration (forward +)",
         "yaw_rate_dps": "yaw rate (left turn +)", "roll_rate_dps": "roll rate (left side up +)",
         "delta_sw_deg": "handwheel angle (left +)", "u_mps": "forward speed", "v_mps": "lateral speed (left +)",
         "x_m": "distance travelled", "y_m": "lateral position (left +)", "ltr": "load transfer ratio (right +)",
         "seat_az_mps2": "seat vertical acceleration (up +)", "seat_ay_mps2": "seat lateral acceleration (left +)",
         "seat_ax_mps2": "seat longitudinal acceleration (forward +)",
         "pitch_rad": "body pitch", "roll_rad": "body roll",
         # summary metrics
         "az_wk_rms_mps2": "Wk-weighted RMS of az at the CG", "az_rms_mps2": "RMS of az at the CG",
         "az_max_mps2": "max |az|", "roll_max_deg": "max |roll|", "pitch_max_deg": "max |pitch|",
         "defl_max_m": "largest strut compression", "defl_min_m": "largest strut extension (negative)",
         "fz_min_N": "lowest tyre load", "ltr_max": "max |LTR|", "ay_max_mps2": "max |ay|",
         "yaw_rate_max_dps": "max |yaw rate|", "stopping_distance_m": "stopping distance",
         "mean_decel_mps2": "mean fully developed deceleration", "delta_sw_0p3g_deg": "handwheel angle at 0.3 g",
         "seat_az_wk_rms_mps2": "Wk-weighted RMS at the seat", "seat_av_comfort_mps2": "vibration total value (comfort)",
         "seat_av_health_mps2": "vibration total value (health)", "rollover_time_s": "rollover time",
         "k_roll_Nm_per_rad": "roll stiffness", "k_pitch_Nm_per_rad": "pitch stiffness",
         "k_warp_Nm_per_rad": "warp stiffness", "k_bounce_front_N_per_m": "front bounce rate",
         "k_bounce_rear_N_per_m": "rear bounce rate", "rsdr": "roll stiffness distribution ratio",
         "vpi": "vehicle property index", "score": "score"}
PREFIX = {"defl": "strut compression {} (compression +)", "ddefl": "strut compression rate {}",
          "fz": "tyre load {}", "fstrut": "strut force {} (pushes the body up)", "zu": "wheel height {} (up +)",
          "road": "road height under {}", "slip": "longitudinal slip {}", "alpha": "slip angle {}",
          "fx": "tyre longitudinal force {}", "fy": "tyre lateral force {}", "omega": "wheel spin {}"}

# 13 colours apart on white; series 13..25 repeat them dashed
COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#c20088", "#222222", "#17becf",
          "#bcbd22", "#003380", "#005c31", "#7f7f7f"]


def unit_of(col):
    """(quantity, unit) of a column or metric name: 'roll_deg' -> ('roll', 'deg'); no suffix: '-'."""
    for suffix, unit in UNITS:
        if col.endswith(suffix) and len(col) > len(suffix):
            return col[: -len(suffix)], unit
    return col, "-"


def readable(col):
    if col in NAMES:
        return NAMES[col]
    base, _ = unit_of(col)
    parts = base.split("_")
    if len(parts) >= 2 and parts[0] in PREFIX:
        return PREFIX[parts[0]].format(" ".join(parts[1:]))
    if base.startswith("p_"):
        return "pressure " + base[2:].replace("_", " ") + " (gauge)"
    return base.replace("_", " ")


def label(col):
    """Axis label: readable name and unit, 'body roll (left side up +) (deg)'."""
    return "%s (%s)" % (readable(col), unit_of(col)[1])


def style(i):
    """gnuplot line style of series i: its colour (13, in turn) and its dash pattern (solid for the
    first 13, then one pattern of its own per further 13: dash j*3+1 long, gap 3), so every pair
    (colour, pattern) is different for any number of series; the same scheme as `ihsim report`."""
    j = i // 13
    return "lc rgb '%s' dt %s" % (COLORS[i % 13], "1" if j == 0 else "(%d,3)" % (3 * j + 1))


def key_layout(n):
    """gnuplot legend settings and the extra canvas height (pixels) for n series: outside the axes,
    at the right for up to 10, else below the plot in up to 6 columns (rows of 22 px)."""
    if n <= 10:
        return ["set key outside right top"], 0
    cols = min(6, n)
    rows = -(-n // cols)
    return ["set key outside below center horizontal maxcols %d" % cols], 22 * rows


def natural_key(name):
    """U1, U1bar, U2, ..., U4, then the rest with numbers as numbers: C1, C2, ..., C10, C18."""
    group = 0 if re.match(r"U\d", name) else 1
    return (group, [(0, int(t), "") if t.isdigit() else (1, 0, t) for t in re.findall(r"\d+|\D+", name)])


def aligned_ranges(lo1, hi1, lo2, hi2, pad=0.05):
    """y ranges of two axes, each holding its data and zero, with zero at the same height on both."""
    n = [max(0.0, -lo1), max(0.0, -lo2)]
    p = [max(0.0, hi1), max(0.0, hi2)]
    fr = [n[i] / (n[i] + p[i]) if n[i] + p[i] > 0 else 0.0 for i in range(2)]
    f = max(fr)  # the zero's height from the bottom, as a fraction of the axis
    out = []
    for i in range(2):
        s = max(n[i] / f if f > 0 else 0.0, p[i] / (1 - f) if f < 1 else 0.0) or 1.0
        s *= 1 + 2 * pad
        out.append((-f * s, (1 - f) * s))
    return out


def split_file_label(arg, exists=None):
    """FILE[=LABEL] -> (FILE, LABEL or ""). Paths may hold '=' (every batch --vary and --critical-speed
    folder does: C1__scenario.speed_kmh=30.0000/trace.csv): the whole argument is the file when it
    exists; otherwise it splits on the last '=' whose left part is an existing file, else the last '='."""
    import os
    exists = exists or os.path.isfile
    if "=" not in arg or exists(arg):
        return arg, ""
    cuts = [i for i, c in enumerate(arg) if c == "="]
    for i in reversed(cuts):
        if exists(arg[:i]):
            return arg[:i], arg[i + 1:]
    i = cuts[-1]
    return arg[:i], arg[i + 1:]


# The comparison tables' metric table (src/study/table.c, docs/TABLES.md: make test checks they agree):
# key -> (label, unit; "yes/no" for a flag)
METRICS = {
    "az_wk_rms_mps2": ("Wk RMS az", "m/s^2"),
    "az_rms_mps2": ("RMS az", "m/s^2"),
    "az_max_mps2": ("peak az", "m/s^2"),
    "seat_az_wk_rms_mps2": ("seat Wk RMS az", "m/s^2"),
    "seat_av_comfort_mps2": ("seat comfort av", "m/s^2"),
    "roll_max_deg": ("peak roll", "deg"),
    "pitch_max_deg": ("peak pitch", "deg"),
    "defl_max_m": ("peak bump travel", "m"),
    "defl_min_m": ("peak rebound travel", "m"),
    "fz_min_N": ("lowest tyre load", "N"),
    "wheel_lift": ("wheel lift", "yes/no"),
    "rollover": ("rollover", "yes/no"),
    "rollover_time_s": ("rollover time", "s"),
    "two_wheel_lift": ("two-wheel lift", "yes/no"),
    "two_wheel_lift_height": ("two wheels lifted 50.8 mm", "yes/no"),
    "ltr_max": ("peak LTR", "-"),
    "delta_sw_0p3g_deg": ("steer at 0.3 g", "deg"),
    "fishhook_amplitude_deg": ("fishhook amplitude", "deg"),
    "ay_max_mps2": ("peak ay", "m/s^2"),
    "yaw_rate_max_dps": ("peak yaw rate", "deg/s"),
    "stopping_distance_m": ("stopping distance", "m"),
    "mean_decel_mps2": ("mean deceleration", "m/s^2"),
    "tyre_out_of_range_s": ("tyre out of range", "s"),
    "wheel_slip_max": ("peak wheel slip", "-"),
    "lift_time_s": ("lift time", "s"),
    "critical_speed_kmh": ("critical speed", "km/h"),
}


def metric_label(key):
    """A metric's name and unit as the tables print them ('peak roll (deg)'); a flag without a unit;
    a key the table does not hold: its readable name and the unit of its suffix."""
    if key in METRICS:
        lab, unit = METRICS[key]
        return lab if unit == "yes/no" else "%s (%s)" % (lab, unit)
    return label(key)


def csv_uncell(s):
    """A text cell as written: drops the single quote ihsim adds before a leading = + - @, tab,
    carriage return or quote against CSV formula injection (ih_csv_uncell in src/study/table.c)."""
    return s[1:] if len(s) > 1 and s[0] == "'" and s[1] in "=+-@\t\r'" else s
