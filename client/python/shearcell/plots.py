"""PNG figures of runs and sweeps (matplotlib, Agg backend).

Figures are built on ``matplotlib.figure.Figure`` with the Agg canvas directly instead
of pyplot: no display is needed, no global figure state leaks between calls, and the
plots work the same in a daemon-side script, a test and a notebook. matplotlib is
imported on first use so the rest of the package runs without it.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

from .trajectory import FREE, MissingDependency, Trajectory, require_numpy_h5py

__all__ = [
    "require_matplotlib",
    "series_from_records",
    "plot_stress_ratio",
    "plot_sweep",
    "sweep_figure",
    "missing_rows",
    "plot_force_distributions",
    "plot_velocity_profile",
    "velocity_profile_from_trajectory",
    "plot_snapshot",
    "plot_trajectory_file",
    "plot_job",
    "plot_sweep_result",
]

PathLike = Union[str, "os.PathLike[str]"]


def require_matplotlib() -> Tuple[Any, Any]:
    """(Figure, FigureCanvasAgg), or an error naming the Debian package."""
    try:
        import matplotlib

        matplotlib.use("Agg", force=False)
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as exc:
        raise MissingDependency(
            f"plotting needs matplotlib ({exc}): install the Debian package "
            "python3-matplotlib (and python3-numpy) and run with /usr/bin/python3"
        ) from exc
    return Figure, FigureCanvasAgg


def _figure(width: float = 6.4, height: float = 4.4) -> Any:
    Figure, FigureCanvasAgg = require_matplotlib()
    fig = Figure(figsize=(width, height), dpi=100)
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Any, out: PathLike) -> Path:
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, format="png")
    return path


def _np() -> Any:
    try:
        import numpy
    except ImportError as exc:
        raise MissingDependency(
            f"plotting needs numpy ({exc}): install the Debian package python3-numpy "
            "and run with /usr/bin/python3"
        ) from exc
    return numpy


def _scalar(value: Any) -> Optional[float]:
    """A number from a bare value or an estimate object {mean, error}."""
    if isinstance(value, Mapping):
        value = value.get("mean", value.get("value"))
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    return float(value)


def _error(value: Any) -> Optional[float]:
    if isinstance(value, Mapping):
        for key in ("error", "stderr", "sigma", "std"):
            if isinstance(value.get(key), (int, float)):
                return float(value[key])
    return None


# --- time series ------------------------------------------------------------------------

def series_from_records(records: Iterable[Mapping[str, Any]], shear_only: bool = False) -> Dict[str, Any]:
    """Columns (numpy arrays) of scalar observables from the service's records."""
    np = _np()
    rows = [r for r in records if not shear_only or r.get("stage") in (None, "shear")]
    names = sorted({k for r in rows for k, v in r.items() if _scalar(v) is not None})
    return {n: np.array([_scalar(r.get(n)) if _scalar(r.get(n)) is not None else np.nan for r in rows]) for n in names}


def _series_from_trajectory(traj: Trajectory) -> Dict[str, Any]:
    out = {}
    for name in traj.observable_names:
        value = traj.observable(name).value
        if getattr(value, "ndim", 0) == 1:
            out[name] = value
    n = min((len(v) for v in out.values()), default=0)
    return {k: v[:n] for k, v in out.items()}


def plot_stress_ratio(source: Union[Trajectory, Sequence[Mapping[str, Any]]], out: PathLike,
                      title: Optional[str] = None) -> Path:
    """q/p (and μ* when recorded) against the shear strain."""
    columns = _series_from_trajectory(source) if isinstance(source, Trajectory) else series_from_records(source)
    if "strain" not in columns or not ("q_over_p" in columns or "q" in columns):
        raise ValueError("the records hold no strain and q/p to plot")
    strain = columns["strain"]
    q_over_p = columns.get("q_over_p")
    if q_over_p is None:
        q_over_p = columns["q"] / columns["p"]
    fig = _figure()
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(strain, q_over_p, lw=1.2, label="q/p")
    if "mu_star" in columns:
        ax.plot(strain, columns["mu_star"], lw=1.0, alpha=0.8, label="μ*")
    ax.set_xlabel("shear strain γ")
    ax.set_ylabel("stress ratio")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title(title or "stress ratio against strain")
    return _save(fig, out)


# --- sweeps -----------------------------------------------------------------------------

def _fit_parameters(fit: Optional[Mapping[str, Any]]) -> Optional[Dict[str, float]]:
    """A, B, C of μ* = A − B e^{−C x}, from the flat or nested shapes a fit object may take;
    None for a fit the service did not call converged (it must be neither drawn nor quoted)."""
    if not fit or fit.get("converged") is False:
        return None
    params = fit.get("parameters", fit)
    out: Dict[str, float] = {}
    for name in ("A", "B", "C"):
        raw = None
        if isinstance(params, Mapping):
            raw = params.get(name, params.get(name.lower()))
        elif isinstance(params, list):
            raw = next((p for p in params if isinstance(p, Mapping) and str(p.get("name", "")).upper() == name), None)
        value = _scalar(raw)
        if value is None:
            return None
        out[name] = value
    return out


def _row_value(row: Mapping[str, Any], name: str) -> Tuple[Optional[float], Optional[float]]:
    """(mean, error bar) of one quantity of a sweep table row."""
    raw = row.get(name)
    for nested in ("quantities", "averages"):
        if raw is None and isinstance(row.get(nested), Mapping):
            raw = row[nested].get(name)
    mean, err = _scalar(raw), _error(raw)
    if err is None:
        err = _scalar(row.get(f"{name}_error"))
    return mean, err


def missing_rows(table: Sequence[Mapping[str, Any]], quantity: str = "mu_star") -> List[Tuple[Any, str]]:
    """(value, reason) of every row without ``quantity``: shown, never dropped silently."""
    out = []
    for row in table:
        if _row_value(row, quantity)[0] is None:
            missing = row.get("missing") or []
            reason = row.get("reason") or (missing[0].get("reason") if missing else None) or "no value"
            out.append((row.get("value"), str(reason)))
    return out


def _short(text: str, width: int = 70) -> str:
    return text if len(text) <= width else text[: width - 1] + "…"


def plot_sweep(table: Sequence[Mapping[str, Any]], out: PathLike, fit: Optional[Mapping[str, Any]] = None,
               parameter: Optional[str] = None, quantity: str = "mu_star") -> Path:
    """μ* (or ``quantity``) against the swept value: see sweep_figure."""
    return _save(sweep_figure(table, fit=fit, parameter=parameter, quantity=quantity), out)


def sweep_figure(table: Sequence[Mapping[str, Any]], fit: Optional[Mapping[str, Any]] = None,
                 parameter: Optional[str] = None, quantity: str = "mu_star") -> Any:
    """The figure of plot_sweep: points with error bars over seeds, and the fit's curve only
    when the service calls it converged (otherwise its reason in the legend, never a curve).
    Values without a critical state are dotted vertical lines with their reason."""
    np = _np()
    points = [(float(r["value"]), *_row_value(r, quantity)) for r in table if _scalar(r.get("value")) is not None]
    points = [p for p in points if p[1] is not None]
    missing = missing_rows(table, quantity)
    if not points and not missing:
        raise ValueError(f"the sweep table has no {quantity} values to plot")
    fig = _figure()
    ax = fig.add_subplot(1, 1, 1)
    if points:
        x = np.array([p[0] for p in points])
        y = np.array([p[1] for p in points])
        err = np.array([p[2] if p[2] is not None else 0.0 for p in points])
        ax.errorbar(x, y, yerr=err, fmt="o", capsize=3, label=f"{quantity} (critical state)")
    for k, (value, reason) in enumerate(missing):
        v = _scalar(value)
        if v is not None:
            ax.axvline(v, color="0.6", linestyle=":", label=_short(f"{value}: {reason}") if k < 4 else None)
    if len(missing) > 4:
        ax.plot([], [], " ", label=f"… and {len(missing) - 4} more values without {quantity}")
    params = _fit_parameters(fit)
    if params is not None and points:
        xs = np.linspace(min(0.0, x.min()), x.max() * 1.05 if x.max() > 0 else 1.0, 200)
        ax.plot(xs, params["A"] - params["B"] * np.exp(-params["C"] * xs), "-",
                label=f"fit {params['A']:.3g} − {params['B']:.3g}·exp(−{params['C']:.3g} x)")
    elif isinstance(fit, Mapping) and fit:
        ax.plot([], [], " ", label=_short("no fit: " + str(fit.get("message") or "not converged")))
    name = (parameter or "value").rsplit("/", 1)[-1]
    ax.set_xlabel("μ_c" if name == "mu_c" else name)
    ax.set_ylabel("μ*" if quantity == "mu_star" else quantity)
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small")
    title = f"{'μ*' if quantity == 'mu_star' else quantity} against {name}"
    ax.set_title(title + (f" (partial: {len(missing)} of {len(table)} values missing)" if missing else ""))
    return fig


# --- analysis ---------------------------------------------------------------------------

def _find(doc: Mapping[str, Any], name: str) -> Optional[Mapping[str, Any]]:
    """``name`` at the top of an analysis document or one level down (e.g. distributions)."""
    if isinstance(doc.get(name), Mapping):
        return doc[name]
    for value in doc.values():
        if isinstance(value, Mapping) and isinstance(value.get(name), Mapping):
            return value[name]
    return None


def _bins(dist: Mapping[str, Any]) -> Optional[Sequence[float]]:
    """Bin centres of a distribution (``x`` in the service's analysis)."""
    return dist.get("x") or dist.get("bin_centers")


DISTRIBUTIONS = (("normal_force", "f_n/<f_n>"), ("tangential_force", "|f_t|/<|f_t|>"),
                 ("rolling_torque", "|M_r|/<|M_r|>"))


def plot_force_distributions(analysis: Mapping[str, Any], out: PathLike) -> Path:
    """P(f/<f>) on log scale for each distribution the analysis holds, with α, β."""
    np = _np()
    found = [(name, label, _find(analysis, name)) for name, label in DISTRIBUTIONS]
    found = [(n, l, d) for n, l, d in found if d and _bins(d) and d.get("density")]
    if not found:
        raise ValueError("the analysis holds no force distributions")
    fig = _figure()
    ax = fig.add_subplot(1, 1, 1)
    for name, label, dist in found:
        x = np.asarray(_bins(dist), dtype=float)
        p = np.asarray(dist["density"], dtype=float)
        n = min(len(x), len(p))
        x, p = x[:n], p[:n]
        keep = p > 0
        text = label
        if isinstance(dist.get("alpha"), (int, float)) and isinstance(dist.get("beta"), (int, float)):
            text += f"  α={dist['alpha']:.2f} β={dist['beta']:.2f}"
        ax.loglog(x[keep], p[keep], "o-", ms=3, lw=1, label=text)
    ax.set_xlabel("x = f/<f>")
    ax.set_ylabel("P(x)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title("force distributions (critical state)")
    return _save(fig, out)


def velocity_profile_from_trajectory(traj: Trajectory, frames: Optional[Sequence[int]] = None,
                                     bins: int = 16) -> Dict[str, List[float]]:
    """<v_x>(y) of free discs over frames, normalised like the service's profile."""
    np = _np()
    if traj.field("velocity") is None:
        raise ValueError(f"{traj.path} stores no velocities")
    indices = list(frames) if frames is not None else list(range(max(0, traj.n_frames // 2), traj.n_frames))
    ys, vs = [], []
    for k in indices:
        fr = traj.frame(k)
        free = fr.kind == FREE
        ys.append(fr.position[free, 1])
        vs.append(fr.velocity[free, 0])
    y = np.concatenate(ys)
    v = np.concatenate(vs)
    lo, hi = float(y.min()), float(y.max())
    edges = np.linspace(lo, hi, bins + 1)
    which = np.clip(np.digitize(y, edges) - 1, 0, bins - 1)
    centers, means = [], []
    for b in range(bins):
        sel = which == b
        if sel.any():
            centers.append((edges[b] + edges[b + 1]) / 2)
            means.append(float(v[sel].mean()))
    scale = max(abs(means[0]), abs(means[-1]), 1e-300) if means else 1.0
    span = hi - lo if hi > lo else 1.0
    return {"y_over_l": [(c - lo) / span for c in centers], "vx_over_v": [m / scale for m in means]}


def plot_velocity_profile(profile: Mapping[str, Any], out: PathLike) -> Path:
    """<v_x>/V against y/L (the analysis ``velocity_profile``, or one computed from frames)."""
    prof = profile if "y_over_l" in profile else _find(profile, "velocity_profile")
    if not prof or not prof.get("y_over_l"):
        raise ValueError("no velocity profile to plot")
    fig = _figure(4.8, 4.8)
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(prof["vx_over_v"], prof["y_over_l"], "o-", ms=3)
    ax.axvline(0, color="0.6", lw=0.8)
    ax.set_xlabel("<v_x> / V")
    ax.set_ylabel("y / L")
    ax.grid(alpha=0.3)
    ax.set_title("velocity profile")
    return _save(fig, out)


# --- packing snapshot ---------------------------------------------------------------------

def _minimum_image(d: Any, box: Optional[Any], boundary: Sequence[str], offset: float) -> Any:
    """Separation vectors under the periodic (and Lees–Edwards) images of the cell."""
    np = _np()
    d = np.array(d, dtype=float)
    if box is None:
        return d
    lx, ly = float(box[0]), float(box[1]) if len(box) > 1 else 0.0
    if len(boundary) > 1 and boundary[1] == "periodic" and ly > 0:
        images = np.round(d[:, 1] / ly)
        d[:, 1] -= images * ly
        d[:, 0] -= images * offset
    if boundary and boundary[0] == "periodic" and lx > 0:
        d[:, 0] -= np.round(d[:, 0] / lx) * lx
    return d


def plot_snapshot(traj: Trajectory, out: PathLike, frame: int = -1, color_by: str = "spin",
                  force_chains: bool = True) -> Path:
    """The packing at a frame: discs coloured by spin (ω) or blocked state (ω = 0), walls
    grey, and force chains as lines between contacting centres, width by normal force."""
    np = _np()
    from matplotlib.collections import EllipseCollection, LineCollection
    from matplotlib.colors import TwoSlopeNorm

    fr = traj.frame(frame)
    pos = np.asarray(fr.position, dtype=float)
    radius = np.asarray(fr.radius, dtype=float)
    kind = np.asarray(fr.kind) if fr.kind is not None else np.zeros(len(radius), dtype=int)
    free = kind == FREE
    fig = _figure(6.4, 6.4)
    ax = fig.add_subplot(1, 1, 1)
    omega = np.asarray(fr.angular_velocity, dtype=float) if fr.angular_velocity is not None else None
    colors: Any
    if color_by == "blocked" and omega is not None:
        colors = np.where(~free, "0.55", np.where(omega == 0.0, "tab:red", "tab:blue")).tolist()
        title = "blocked (red) and rotating (blue) discs"
        coll = EllipseCollection(2 * radius, 2 * radius, 0, units="xy", offsets=pos,
                                 offset_transform=ax.transData, facecolors=colors,
                                 edgecolors="k", linewidths=0.3)
        ax.add_collection(coll)
    elif omega is not None:
        limit = float(np.max(np.abs(omega[free]))) if free.any() else 1.0
        limit = limit if limit > 0 else 1.0
        coll = EllipseCollection(2 * radius[free], 2 * radius[free], 0, units="xy", offsets=pos[free],
                                 offset_transform=ax.transData, cmap="coolwarm",
                                 norm=TwoSlopeNorm(0.0, -limit, limit), edgecolors="k", linewidths=0.3)
        coll.set_array(omega[free])
        ax.add_collection(coll)
        fig.colorbar(coll, ax=ax, shrink=0.7, label="ω")
        title = "discs coloured by spin ω"
    else:
        coll = EllipseCollection(2 * radius[free], 2 * radius[free], 0, units="xy", offsets=pos[free],
                                 offset_transform=ax.transData, facecolors="tab:blue",
                                 edgecolors="k", linewidths=0.3)
        ax.add_collection(coll)
        title = "packing"
    if color_by != "blocked" and (~free).any():
        ax.add_collection(EllipseCollection(2 * radius[~free], 2 * radius[~free], 0, units="xy",
                                            offsets=pos[~free], offset_transform=ax.transData,
                                            facecolors="0.55", edgecolors="k", linewidths=0.3))
    contacts = fr.contacts
    if force_chains and contacts is not None and len(contacts) and contacts.normal_force is not None:
        pair = np.asarray(contacts.pair, dtype=int)
        fn = np.asarray(contacts.normal_force, dtype=float)
        d = _minimum_image(pos[pair[:, 1]] - pos[pair[:, 0]], fr.box, fr.boundary, fr.lees_edwards_offset)
        start = pos[pair[:, 0]]
        segments = np.stack([start, start + d], axis=1)
        mean = float(fn[fn > 0].mean()) if (fn > 0).any() else 1.0
        widths = np.clip(1.5 * fn / mean, 0.05, 6.0)
        ax.add_collection(LineCollection(segments, linewidths=widths, colors="k", alpha=0.8))
        title += ", force chains"
    ax.set_aspect("equal")
    lo = (pos - radius[:, None]).min(axis=0)
    hi = (pos + radius[:, None]).max(axis=0)
    if fr.box is not None and fr.boundary and fr.boundary[0] == "periodic":
        lo[0], hi[0] = min(lo[0], 0.0), max(hi[0], float(fr.box[0]))
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_title(f"{title} (frame {fr.index}, step {fr.step})", fontsize=9)
    return _save(fig, out)


# --- bundles used by the command line -------------------------------------------------------

def plot_trajectory_file(path: PathLike, out_dir: PathLike, prefix: Optional[str] = None) -> List[Path]:
    """Every figure a trajectory alone supports: q/p, velocity profile, snapshots."""
    require_numpy_h5py()
    out = Path(out_dir)
    prefix = prefix or Path(path).stem
    written: List[Path] = []
    with Trajectory(path) as traj:
        if traj.observable_names:
            written.append(plot_stress_ratio(traj, out / f"{prefix}-stress-ratio.png"))
        if traj.n_frames:
            written.append(plot_snapshot(traj, out / f"{prefix}-snapshot-spin.png", color_by="spin"))
            written.append(plot_snapshot(traj, out / f"{prefix}-snapshot-blocked.png", color_by="blocked"))
            if traj.field("velocity") is not None:
                written.append(plot_velocity_profile(velocity_profile_from_trajectory(traj),
                                                     out / f"{prefix}-velocity-profile.png"))
    return written


def plot_job(job: Any, out_dir: PathLike) -> List[Path]:
    """Figures of a finished job: q/p from its records, distributions and velocity profile
    from its analysis, snapshots from its trajectory (downloaded beside the figures)."""
    from .errors import Conflict

    out = Path(out_dir)
    written = [plot_stress_ratio(job.observables(), out / f"{job.id}-stress-ratio.png", title=f"job {job.id}")]
    try:
        analysis = job.analysis()
    except Conflict:
        analysis = None
    if analysis:
        for fn, name in ((plot_force_distributions, "force-distributions"), (plot_velocity_profile, "velocity-profile")):
            try:
                written.append(fn(analysis, out / f"{job.id}-{name}.png"))
            except ValueError:
                pass
    try:
        trajectory = job.download(out / f"{job.id}.h5")
    except Conflict:
        return written
    with Trajectory(trajectory) as traj:
        if traj.n_frames:
            written.append(plot_snapshot(traj, out / f"{job.id}-snapshot-spin.png", color_by="spin"))
            written.append(plot_snapshot(traj, out / f"{job.id}-snapshot-blocked.png", color_by="blocked"))
    return written


def plot_sweep_result(sweep: Any, out_dir: PathLike) -> List[Path]:
    """μ* against the swept parameter with the service's fit."""
    return [plot_sweep(sweep.table, Path(out_dir) / f"{sweep.id}-mu-star.png", fit=sweep.fit,
                       parameter=sweep.parameter)]
