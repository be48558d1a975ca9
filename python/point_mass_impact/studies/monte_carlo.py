"""Many impacts with parameters and incidence drawn from distributions (seeded): the share
of backward rebounds and histograms of R_et and alpha_2 per rule (the target rules under
both target models, side by side), with what was drawn, clamped and refused counted.

Distributions are truncated to the quantity's allowed range (the FMU's range of the
variable it sets), never clipped: a normal law is resampled until every value lies in
range (the truncated normal law); a uniform or log-uniform law or a constant whose
bounds leave the range is refused before anything is drawn."""

from __future__ import annotations

import math
import re

from ..batch import PHASES
from ..validate import InputError
from ._common import BACKWARD, np, pd, plt, rules, target_variants
from ._options import K_N, flag
from ._options import OPTIONS as OPTION_SPECS

#: Distribution per drawn quantity: "uniform:LO:HI", "normal:MEAN:SD", "loguniform:LO:HI" or a number.
DEFAULT_DISTRIBUTIONS = {"R_en": "uniform:0.02:0.6", "alpha_deg": "uniform:1:89", "phi_deg": "uniform:20:40",
                         "k_ratio": "loguniform:0.1:1.5", "zeta_t": "uniform:0.05:0.5", "v_i": "uniform:2:20"}
OPTIONS = ["target", "separation", "normal_damping", "rules", "cases", "seed", "distributions", "target_unreachable", "target_models",
           "table"]
#: A normal law whose truncation to the range keeps less than this share is refused (the
#: resampling would mostly throw draws away, and the law is not what was meant).
MIN_ACCEPTANCE = 1e-3
#: The per-case table is written as CSV up to this many rows, as NumPy columns (.npz) above
#: (CSV costs about 4 us a row here, more than the impact itself); --table says otherwise.
CSV_ROWS = 400_000


def _phi(x):
    return math.exp(-0.5 * x * x) / math.sqrt(2 * math.pi)


def _Phi(x):
    return 0.5 * math.erfc(-x / math.sqrt(2))


class Distribution:
    """A parsed distribution of one quantity, checked against its range."""

    def __init__(self, key: str, spec, info):
        self.key, self.spec, self.info = key, str(spec).strip(), info
        self.option = OPTION_SPECS[key]
        label = f"{flag('dist_' + key)} {self.spec}"
        self.label = label
        if not self.spec:
            raise InputError(f"{flag('dist_' + key)} {str(spec)!r} is empty: give uniform:LO:HI, normal:MEAN:SD, loguniform:LO:HI "
                             f"or a number (default {DEFAULT_DISTRIBUTIONS[key]})")
        kind, *args = self.spec.split(":")
        self.unit = self.option.unit_of(info)
        where = f"{self.option.range_text(info)}{(' ' + self.unit) if self.unit else ''}"
        self.where = where
        try:
            numbers = [float(x) for x in (args or [kind])]
        except ValueError:
            raise InputError(f"{label}: expected uniform:LO:HI, normal:MEAN:SD, loguniform:LO:HI or a number") from None
        if not args:
            self.kind, self.a, self.b = "constant", numbers[0], numbers[0]
        elif kind in ("uniform", "normal", "loguniform") and len(numbers) == 2:
            self.kind, (self.a, self.b) = kind, numbers
        elif kind in ("uniform", "normal", "loguniform"):
            raise InputError(f"{label}: {kind} takes two numbers ({kind}:{'MEAN:SD' if kind == 'normal' else 'LO:HI'})")
        else:
            raise InputError(f"{label}: unknown kind {kind!r}; expected uniform:LO:HI, normal:MEAN:SD, loguniform:LO:HI or a number")
        if not all(math.isfinite(x) for x in numbers):
            raise InputError(f"{label}: the numbers must be finite (allowed {where})")
        inside = lambda x: bool(self.option.allowed(info, np.array([x]))[0])  # noqa: E731
        if self.kind == "constant":
            if not inside(self.a):
                raise InputError(f"{label}: {kind.strip()} is out of range: allowed {where}")
        elif self.kind in ("uniform", "loguniform"):
            if not self.a < self.b:
                raise InputError(f"{label}: LO < HI is needed (a single value is written as a number)")
            if self.kind == "loguniform" and self.a <= 0:
                raise InputError(f"{label}: loguniform needs 0 < LO (log of {self.a:g})")
            # The bounds as typed (1e-400 is not shown as 0).
            bad = [f"{name} = {text.strip()}" for name, x, text in (("LO", self.a, args[0]), ("HI", self.b, args[1])) if not inside(x)]
            if bad:
                raise InputError(f"{label}: {' and '.join(bad)} outside the allowed range {where} (a law is truncated, "
                                 "never clipped; give bounds inside the range)")
        else:
            if not self.b > 0:
                raise InputError(f"{label}: SD must be > 0 (a single value is written as a number)")
            self.lo, self.hi = self._range()
            self.acceptance = _Phi((self.hi - self.a) / self.b) - _Phi((self.lo - self.a) / self.b)
            if self.acceptance < MIN_ACCEPTANCE:
                share = f"{self.acceptance:.3g}" if self.acceptance > 0 else "less than 1e-300"
                raise InputError(f"{label}: only a share {share} of this normal law lies in the allowed range {where} "
                                 f"(at least {MIN_ACCEPTANCE:g} is needed: give a MEAN inside the range or a larger SD)")
        self.rejected = 0

    def _range(self):
        o, info = self.option, self.info
        if o.kind == "var":
            var = info.variables[o.var]
            scale = (180 / math.pi if o.deg else 1.0) / o.factor
            return var.min * scale, var.max * scale
        return o.low, o.high

    def law(self) -> str:
        if self.kind == "normal":
            return f"normal({self.a:g}, {self.b:g}) truncated to {self.where} by resampling"
        if self.kind == "constant":
            return f"constant {self.a:g}"
        return f"{self.kind} on [{self.a:g}, {self.b:g}]"

    def truncated_moments(self):
        """Mean and standard deviation of the law drawn (for the normal: the truncated law's)."""
        if self.kind == "constant":
            return self.a, 0.0
        if self.kind == "uniform":
            return 0.5 * (self.a + self.b), (self.b - self.a) / math.sqrt(12)
        if self.kind == "loguniform":
            la, lb = math.log(self.a), math.log(self.b)
            mean = (self.b - self.a) / (lb - la)
            second = (self.b**2 - self.a**2) / (2 * (lb - la))
            return mean, math.sqrt(max(0.0, second - mean**2))
        al, be = (self.lo - self.a) / self.b, (self.hi - self.a) / self.b
        pa = _phi(al) if math.isfinite(al) else 0.0
        pb = _phi(be) if math.isfinite(be) else 0.0
        z = self.acceptance
        ta = al * pa if math.isfinite(al) else 0.0
        tb = be * pb if math.isfinite(be) else 0.0
        mean = self.a + self.b * (pa - pb) / z
        var = self.b**2 * (1 + (ta - tb) / z - ((pa - pb) / z) ** 2)
        return mean, math.sqrt(max(0.0, var))

    def draw(self, n: int, rng) -> np.ndarray:
        if self.kind == "constant":
            return np.full(n, self.a)
        if self.kind == "uniform":
            return rng.uniform(self.a, self.b, n)
        if self.kind == "loguniform":
            return np.exp(rng.uniform(math.log(self.a), math.log(self.b), n))
        out = np.empty(n)
        filled = 0
        while filled < n:
            want = n - filled
            batch = rng.normal(self.a, self.b, int(want / self.acceptance * 1.1) + 16)
            accepted = np.flatnonzero(self.option.allowed(self.info, batch))
            if len(accepted) >= want:
                self.rejected += int(accepted[want - 1] + 1 - want)  # the draws refused before the last one kept
                accepted = accepted[:want]
            else:
                self.rejected += len(batch) - len(accepted)
            out[filled:filled + len(accepted)] = batch[accepted]
            filled += len(accepted)
        return out


def distributions(ctx) -> dict:
    given = ctx.option("distributions", {}) or {}
    unknown = [k for k in given if k not in DEFAULT_DISTRIBUTIONS]
    if unknown:
        raise InputError(f"unknown distribution {unknown[0]!r}; one of {', '.join(DEFAULT_DISTRIBUTIONS)}")
    # A law given empty is refused (Distribution), never replaced by the default.
    return {key: Distribution(key, given[key] if given.get(key) is not None else default, ctx.info)
            for key, default in DEFAULT_DISTRIBUTIONS.items()}


def variants(ctx):
    return target_variants(ctx, rules(ctx))


def case_columns(ctx, drawn, rule, model):
    cases = {"tangential_damping": rule, "R_en": drawn["R_en"], "k_n": K_N, "k_t": K_N * drawn["k_ratio"], "zeta_t": drawn["zeta_t"],
             "R_et_target": float(ctx.option("target", 0.0)), "phi_deg": drawn["phi_deg"], "v_i": drawn["v_i"],
             "alpha_1_deg": drawn["alpha_deg"], "separation": ctx.option("separation", "overlap"),
             "normal_damping": ctx.option("normal_damping", "restitution")}
    if ctx.info.has("target_unreachable"):
        cases["target_unreachable"] = ctx.option("target_unreachable", "nearest")
    if model is not None:
        cases["target_model"] = model
    return cases


def check(ctx):
    """Before anything runs: the distributions, the table format and one case per variant
    through the FMU's initialization (what it refuses for every case, e.g. an R_en law
    below what separation = force can restitute, is refused here)."""
    ctx.state["distributions"] = distributions(ctx)
    table = ctx.option("table", "auto")
    if table not in ("auto", "csv", "npz", "none"):
        raise InputError(f"--table {table}: one of auto, csv, npz, none")
    # A value each law can draw: the middle of a range, a normal's mean (or its range's end nearest it).
    probe = {}
    for k, d in ctx.state["distributions"].items():
        if d.kind in ("uniform", "loguniform"):
            probe[k] = 0.5 * (d.a + d.b)
        elif d.kind == "normal":
            probe[k] = d.a if d.option.allowed(ctx.info, np.array([d.a]))[0] else float(d.draw(1, np.random.default_rng(0))[0])
        else:
            probe[k] = d.a
    for d in ctx.state["distributions"].values():
        d.rejected = 0
    _probe_bounds(ctx, probe)
    return [case_columns(ctx, probe, rule, model) for rule, model in variants(ctx)]


#: How far (in SD) from its mean a normal law is probed through the FMU.
NORMAL_REACH = 6.0


def _probe_bounds(ctx, probe):
    """Each law's bounds (LO and HI, the constant, a normal's MEAN -/+ 6 SD) through the
    FMU's initialization, the other quantities at the probe's values, rule given: what the
    FMU refuses there and the
    model description cannot say (k_t/k_n outside [1e-9, 1e9], R_en <= exp(-2) under
    separation = force) is refused before anything is drawn, with the FMU's reason. The
    FMU's checks are monotone in each bound, so a law whose bounds pass has no refused
    value inside them for that reason."""
    from ..batch import run_impacts

    bounds = []
    for key, d in ctx.state["distributions"].items():
        if d.kind in ("uniform", "loguniform"):
            bounds += [(key, "LO", d.a), (key, "HI", d.b)]
        elif d.kind == "constant":
            bounds.append((key, "the value", d.a))
        else:
            # A normal law has no bounds: its reach, MEAN -/+ NORMAL_REACH SD (drawn beyond with a
            # probability of 2e-9), cut to the range (just inside an open end).
            for sign in (-1, 1):
                x = min(max(d.a + sign * NORMAL_REACH * d.b, d.lo), d.hi)
                if not d.option.allowed(ctx.info, np.array([x]))[0]:
                    x = float(np.nextafter(x, d.a))
                if d.option.allowed(ctx.info, np.array([x]))[0]:
                    bounds.append((key, f"MEAN {'-' if sign < 0 else '+'} {NORMAL_REACH:g} SD (cut to the range)", x))
    if not bounds:
        return
    rows = []
    for key, _, x in bounds:
        case = case_columns(ctx, probe | {key: np.array([x])}, "given", None)
        rows.append({k: (float(v[0]) if isinstance(v, np.ndarray) else v) for k, v in case.items()
                     if k not in ("R_et_target", "target_unreachable", "target_model")})
    r = run_impacts(pd.DataFrame(rows), fmu=ctx.fmu, workers=1, progress=False)
    for (key, which, x), error in zip(bounds, r.error):
        if isinstance(error, str):
            d = ctx.state["distributions"][key]
            raise InputError(f"{d.label}: the FMU refuses {which} = {x:g}{(' ' + d.unit) if d.unit else ''} with the other "
                             f"quantities at their laws' middles: {error}")


#: target_model of the rules without one (1 and 2) in the tables: a word, not an empty cell
#: (which CSV readers take as missing, making the column's type change down the file).
NO_TARGET_MODEL = "none"

#: The per-case results kept for every rule (the rest of run_impacts' columns are inputs).
PER_CASE_RESULTS = ["R_en_last", "R_et_last", "alpha_2_last_deg", "zeta_t_impact", "target_status", "phase", "error"]


def long_table(inputs, results):
    """One row per case and rule: the inputs, then that rule's results."""
    frames = []
    for (rule, model), res in results.items():
        frame = pd.concat([inputs, res], axis=1)
        frame.insert(0, "target_model", model or NO_TARGET_MODEL)
        frame.insert(0, "rule", rule)
        frames.append(frame)
    table = pd.concat(frames, ignore_index=True)
    table["rule"] = table.rule.astype("category")
    table["target_model"] = table.target_model.astype("category")
    return table


def npz_columns(inputs, results, status_items) -> dict:
    """The per-case table as plain NumPy arrays (numpy.load needs no pickle): `case_NAME`
    the inputs, `variants` the rule (target model) of each K, `K_NAME` its float results,
    `K_target_status` and `K_phase` codes into `target_status_items` and `phase_items`
    (-1: none), and the refused cases sparse: `K_error_rows` with `K_error_text`."""
    columns = {f"case_{c}": inputs[c].to_numpy() for c in inputs.columns}
    columns["variants"] = np.array([rule + (f" ({model})" if model else "") for rule, model in results])
    for k, res in enumerate(results.values()):
        for c in ("R_en_last", "R_et_last", "alpha_2_last_deg", "zeta_t_impact"):
            columns[f"{k}_{c}"] = res[c].to_numpy()
        for c, items in (("target_status", status_items), ("phase", PHASES)):
            columns[f"{c}_items"] = np.array(items, dtype=str)
            columns[f"{k}_{c}"] = pd.Categorical(res[c], categories=items).codes.astype(np.int8)
        bad = res.error.notna().to_numpy()
        columns[f"{k}_error_rows"] = np.flatnonzero(bad)
        columns[f"{k}_error_text"] = np.array(res.error[bad].tolist(), dtype=str)
    return columns


def reason(message: str) -> str:
    """A refusal's message with its numbers taken out, so that refusals can be counted by cause."""
    return re.sub(r"(?<![A-Za-z_\d.])[-+]?\d+(\.\d+)?([eE][-+]?\d+)?", "#", message)


def run(ctx):
    n = int(ctx.option("cases", 20000))
    rng = np.random.default_rng(int(ctx.option("seed", 1)))
    dists = ctx.state["distributions"]
    drawn = {key: d.draw(n, rng) for key, d in dists.items()}
    draws = []
    for key, d in dists.items():
        x = drawn[key]
        mean, sd = d.truncated_moments()
        # Named as the per-case table's column (alpha_deg is drawn as alpha_1_deg).
        draws.append({"quantity": "alpha_1_deg" if key == "alpha_deg" else key, "spec": d.spec, "law": d.law(), "unit": d.unit, "drawn": n, "rejected_by_truncation": d.rejected,
                      "min": float(x.min()), "max": float(x.max()), "mean": float(x.mean()), "sd": float(x.std()),
                      "law_mean": mean, "law_sd": sd})
    draws = pd.DataFrame(draws)
    ctx.csv(draws, "monte_carlo_draws.csv")
    ctx.say("  drawn (per case, shared by every rule):")
    for row in draws.itertuples():
        ctx.say(f"    {row.quantity}: {row.law}: {row.min:.4g} .. {row.max:.4g}, mean {row.mean:.4g}, sd {row.sd:.4g}"
                + (f" ({row.rejected_by_truncation} draws outside the range redrawn)" if row.rejected_by_truncation else ""))
    inputs = pd.DataFrame({"case": np.arange(n), "R_en": drawn["R_en"], "k_ratio": drawn["k_ratio"], "zeta_t": drawn["zeta_t"],
                           "phi_deg": drawn["phi_deg"], "v_i": drawn["v_i"], "alpha_1_deg": drawn["alpha_deg"]})
    results, summary, refusals, hist = {}, [], [], []
    for rule, model in variants(ctx):
        r = ctx.batch(case_columns(ctx, drawn, rule, model), inputs=False)
        ok = r.error.isna().to_numpy()
        label = rule if model is None else f"{rule} ({model})"
        status = r.target_status.astype(object).to_numpy()
        reasons = pd.Series(r.error[~ok].map(reason)).value_counts()
        for text, count in reasons.items():
            refusals.append({"rule": rule, "target_model": model or NO_TARGET_MODEL, "reason": text, "count": int(count)})
        good = r[ok]
        backward = int((good.R_et_last < BACKWARD).sum())
        summary.append({"rule": rule, "target_model": model or NO_TARGET_MODEL, "cases": n, "simulated": int(ok.sum()), "refused": int((~ok).sum()),
                        "reached": int((status == "reached").sum()), "target_below_range": int((status == "nearest_below").sum()),
                        "target_above_range": int((status == "nearest_above").sum()), "no_takeoff_model": int((status == "no_takeoff").sum()),
                        "backward": backward, "backward_share_of_simulated": backward / ok.sum() if ok.sum() else np.nan,
                        "R_et_median": float(good.R_et_last.median()) if len(good) else np.nan,
                        "alpha_2_deg_median": float(good.alpha_2_last_deg.median()) if len(good) else np.nan,
                        "refusal_reasons": "; ".join(f"{c} x {t}" for t, c in reasons.items())})
        # float32 is plenty for a histogram, and halves what the variants keep.
        hist.append((label, good.R_et_last.to_numpy(np.float32), good.alpha_2_last_deg.to_numpy(np.float32)))
        results[(rule, model or "")] = pd.DataFrame({c: r[c].to_numpy() for c in PER_CASE_RESULTS})
        del r, good
    rows = n * len(results)
    fmt = ctx.option("table", "auto")
    if fmt == "auto":
        fmt = "csv" if rows <= CSV_ROWS else "npz"
    # The long table (one row per case and rule) only where it is small: at 10^6 cases its
    # repeated inputs alone would take half a GB. `cases` and `results` always hold it all.
    table = long_table(inputs, results) if rows <= CSV_ROWS or fmt == "csv" else None
    if fmt == "csv":
        ctx.csv(table, "monte_carlo.csv")
    elif fmt == "npz":
        path = ctx.folder() / "monte_carlo.npz"
        np.savez(path, **npz_columns(inputs, results, list(ctx.info.variables["target_status"].items)))
        ctx.written.append(path)
        ctx.say(f"  per-case table: monte_carlo.npz ({rows:,} impacts > {CSV_ROWS:,}: NumPy columns, numpy.load; see "
                f"monte_carlo.npz_columns in the package; --table csv for CSV)")
    summary = pd.DataFrame(summary)
    ctx.csv(summary, "monte_carlo_summary.csv")
    ctx.csv(pd.DataFrame(refusals, columns=["rule", "target_model", "reason", "count"]), "monte_carlo_refusals.csv")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    styles = ["-", "--", "-.", ":"]
    for k, (label, ret, a2) in enumerate(hist):
        style = dict(histtype="step", ls=styles[k % 4], lw=1.0 + 0.4 * (k // 4))
        axes[0].hist(ret, bins=80, label=label, **style)
        axes[1].hist(a2, bins=80, label=label, **style)
    axes[0].axvline(0, color="k", lw=0.6)
    axes[0].set_xlabel("R_et (dimensionless; < 0: backward)"), axes[1].set_xlabel("alpha_2 (deg; < 0: backward)")
    for ax in axes:
        ax.set_ylabel("simulated impacts (count)"), ax.legend(fontsize=7)
    simulated, refused = int(summary.simulated.sum()), int(summary.refused.sum())
    fig.suptitle(f"Monte Carlo: {simulated:,} simulated impacts ({refused:,} refused cases not shown), seed {ctx.option('seed', 1)}")
    ctx.png(fig, "monte_carlo_histograms.png")
    for row in summary.itertuples():
        label = row.rule if row.target_model == NO_TARGET_MODEL else f"{row.rule} ({row.target_model})"
        clamped = row.target_below_range + row.target_above_range
        text = (f"  {label}: {100 * row.backward_share_of_simulated:.2f} % backward of {row.simulated:,} simulated"
                if row.simulated else f"  {label}: nothing simulated")
        text += f"; {row.refused:,} refused"
        if row.refused:
            text += f" ({row.refusal_reasons})"
        if clamped:
            # nearest_above: the target lies above what any zeta_t reaches, so R_et is below it (and the reverse).
            text += (f"; {clamped:,} clamped to the nearest reachable R_et ({row.target_above_range:,} with the target above the "
                     f"reachable range, R_et below it; {row.target_below_range:,} with the target below it, R_et above it)")
        if row.no_takeoff_model:
            text += f"; {row.no_takeoff_model:,} where the with_cap model found no take-off (the stick model's zeta_t kept)"
        if row.simulated:
            text += f"; median R_et {row.R_et_median:+.4f}"
        ctx.say(text)
    return {"table": table, "cases": inputs, "results": results, "summary": summary, "draws": draws,
            "refusals": pd.DataFrame(refusals, columns=["rule", "target_model", "reason", "count"])}
