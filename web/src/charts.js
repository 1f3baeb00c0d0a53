// Thin wrappers over uPlot (global `uPlot`, loaded by index.html): line charts that grow
// as records arrive, an optional shaded x-window with mean ± error bands (the critical
// state), log axes for distributions, and points with error bars for sweeps.

const COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"];

function chartWidth(container) {
  return Math.max(320, Math.min(container.clientWidth || 480, 560));
}

// Draws the critical-state window and, per series, its mean line with the ± error band.
function windowPlugin(chart) {
  return {
    hooks: {
      drawSeries: [],
      draw: [(u) => {
        const w = chart.window;
        if (!w) return;
        const ctx = u.ctx;
        const x0 = u.valToPos(w.begin, "x", true), x1 = u.valToPos(w.end, "x", true);
        const top = u.bbox.top, height = u.bbox.height;
        ctx.save();
        ctx.fillStyle = "rgba(255, 200, 0, 0.15)";
        ctx.fillRect(x0, top, x1 - x0, height);
        u.series.forEach((s, i) => {
          const m = i > 0 && chart.means ? chart.means[i - 1] : null;
          if (!m || m.mean == null) return;
          const y = u.valToPos(m.mean, s.scale, true);
          const e0 = u.valToPos(m.mean - m.error, s.scale, true);
          const e1 = u.valToPos(m.mean + m.error, s.scale, true);
          ctx.fillStyle = "rgba(0, 0, 0, 0.12)";
          ctx.fillRect(x0, Math.min(e0, e1), x1 - x0, Math.abs(e1 - e0));
          ctx.strokeStyle = COLORS[(i - 1) % COLORS.length];
          ctx.setLineDash([6, 4]);
          ctx.lineWidth = 2;
          ctx.beginPath();
          ctx.moveTo(x0, y);
          ctx.lineTo(x1, y);
          ctx.stroke();
        });
        ctx.restore();
      }],
    },
  };
}

// Vertical error bars under each point of series i (errors[i - 1][k]).
function errorBarPlugin(chart) {
  return {
    hooks: {
      draw: [(u) => {
        if (!chart.errors) return;
        const ctx = u.ctx;
        ctx.save();
        ctx.lineWidth = 1.5;
        u.series.forEach((s, i) => {
          const errs = i > 0 ? chart.errors[i - 1] : null;
          if (!errs || !s.show) return;
          ctx.strokeStyle = COLORS[(i - 1) % COLORS.length];
          u.data[0].forEach((x, k) => {
            const y = u.data[i][k], e = errs[k];
            if (y == null || e == null || !isFinite(e)) return;
            const cx = u.valToPos(x, "x", true);
            const lo = u.valToPos(y - e, s.scale, true), hi = u.valToPos(y + e, s.scale, true);
            ctx.beginPath();
            ctx.moveTo(cx, lo); ctx.lineTo(cx, hi);
            ctx.moveTo(cx - 4, lo); ctx.lineTo(cx + 4, lo);
            ctx.moveTo(cx - 4, hi); ctx.lineTo(cx + 4, hi);
            ctx.stroke();
          });
        });
        ctx.restore();
      }],
    },
  };
}

// Tick labels of log axes: uPlot's default rounds 1e-4 to "0".
const logTicks = (u, splits) => splits.map((v) => (v == null ? "" :
  v >= 0.01 && v < 1e4 ? String(+v.toPrecision(3)) : v.toExponential(0)));

// A 5% margin (or ±1 around a single value) so points on the edges stay visible.
function padded(lo, hi) {
  if (lo == null || hi == null) return [0, 1];
  const span = hi - lo || Math.abs(hi) || 1;
  return [lo - 0.05 * span, hi + 0.05 * span];
}

export class Chart {
  // series: [{label, points?: bool, dash?: [..]}]; options: {title, x, logX, logY, height}
  constructor(container, { title, x, series, logX = false, logY = false, height = 220, onPick }) {
    this.container = container;
    this.window = null;
    this.means = null;
    this.errors = null;
    this.data = [[], ...series.map(() => [])];
    const opts = {
      title,
      width: chartWidth(container),
      height,
      scales: {
        x: { time: false, distr: logX ? 3 : 1, range: logX ? undefined : (u, lo, hi) => padded(lo, hi) },
        y: { distr: logY ? 3 : 1, range: logY ? undefined : (u, lo, hi) => this.yRange(lo, hi) },
      },
      axes: [{ label: x, values: logX ? logTicks : undefined }, { size: 60, values: logY ? logTicks : undefined }],
      legend: { live: true },
      cursor: { drag: { x: true, y: false } },
      series: [
        { label: x },
        ...series.map((s, i) => ({
          label: s.label,
          stroke: COLORS[i % COLORS.length],
          width: s.points ? 0 : 1.5,
          dash: s.dash,
          spanGaps: true,
          points: { show: !!s.points, size: s.points ? 7 : 4, fill: COLORS[i % COLORS.length] },
        })),
      ],
      plugins: [windowPlugin(this), errorBarPlugin(this)],
    };
    if (onPick) {
      opts.hooks = {
        ready: [(u) => u.over.addEventListener("click", () => {
          if (u.cursor.idx != null) onPick(u.cursor.idx);
        })],
      };
    }
    this.plot = new uPlot(opts, this.data, container);
  }

  // The data's y span widened to hold every error bar, with a margin.
  yRange(lo, hi) {
    (this.errors || []).forEach((errs, i) => {
      if (!errs) return;
      this.data[i + 1].forEach((y, k) => {
        if (y == null || errs[k] == null) return;
        lo = Math.min(lo, y - errs[k]);
        hi = Math.max(hi, y + errs[k]);
      });
    });
    return padded(lo, hi);
  }

  // Appends one x with a value per series (null for a gap).
  push(x, values) {
    this.data[0].push(x);
    values.forEach((v, i) => this.data[i + 1].push(v));
  }

  replace(xs, columns) {
    this.data = [xs, ...columns];
  }

  redraw() {
    this.plot.setData(this.data);
    // What is drawn, for people reading the DOM (and the browser tests).
    this.container.dataset.points = String(this.data[0].length);
  }

  points() { return this.data[0].length; }

  setWindow(begin, end, means) {
    this.window = begin != null && end != null ? { begin, end } : null;
    this.means = means;
    this.plot.redraw(false);
  }

  setErrors(errors) { this.errors = errors; }

  destroy() { this.plot.destroy(); }
}
