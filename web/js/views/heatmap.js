// The relocalization heatmap: the score-matrix window (keyframes up, observations left to
// right, newest on the right), the best line, the prior band, a colour scale with its legend.
// The live panel's, and the flights page's (js/replay.js) over a recorded heatmap.
import { $, fitCanvas, heatRgb, experienceNote } from '../util.js';

const M = { left: 46, right: 58, top: 10, bottom: 24 };

export class HeatmapView {
  // canvas, label: the elements drawn on; empty: what an empty heatmap says.
  constructor({ canvas = $('heatmap-canvas'), label = $('heatmap-label'), empty = 'no heatmap: not relocalizing or repeating' } = {}) {
    this.canvas = canvas;
    this.label = label;
    this.empty = empty;
    this.msg = null;
    this.cells = document.createElement('canvas');
    new ResizeObserver(() => this.draw()).observe(this.canvas);
    this.draw();
  }

  // empty: what to say instead of the heatmap from now on (the constructor's when not given).
  clear(empty) {
    if (empty !== undefined) this.empty = empty;
    this.msg = null;
    this.draw();
  }

  onHeatmap(msg) {
    const n = msg.rows * msg.cols;
    if (!(msg.rows > 0 && msg.cols > 0) || !Array.isArray(msg.values) || msg.values.length !== n) return;
    this.msg = msg;
    // One pixel per cell, scaled up without smoothing when drawn.
    this.cells.width = msg.cols;
    this.cells.height = msg.rows;
    const cctx = this.cells.getContext('2d');
    const data = cctx.createImageData(msg.cols, msg.rows);
    const scale = msg.scale || 255;
    for (let r = 0; r < msg.rows; r += 1) {
      const y = msg.rows - 1 - r;  // row 0 (first keyframe) at the bottom
      for (let c = 0; c < msg.cols; c += 1) {
        const [R, G, B] = heatRgb(msg.values[r * msg.cols + c] / scale);
        const i = (y * msg.cols + c) * 4;
        data.data[i] = R; data.data[i + 1] = G; data.data[i + 2] = B; data.data[i + 3] = 255;
      }
    }
    cctx.putImageData(data, 0, 0);
    this.draw();
  }

  draw() {
    const { ctx, w, h } = fitCanvas(this.canvas, 2);
    ctx.clearRect(0, 0, w, h);
    const px = M.left, py = M.top, pw = w - M.left - M.right, ph = h - M.top - M.bottom;
    this.legend(ctx, w - M.right + 14, py, 14, ph);
    const m = this.msg;
    ctx.strokeStyle = '#2a3441';
    ctx.strokeRect(px - 0.5, py - 0.5, pw + 1, ph + 1);
    if (!m) {
      this.label.textContent = '';
      ctx.fillStyle = '#8b98a8';
      ctx.font = '14px "DejaVu Sans", sans-serif';
      ctx.textAlign = 'center';
      ctx.fillText(this.empty, px + pw / 2, py + ph / 2);
      ctx.textAlign = 'left';
      this.canvas.setAttribute('aria-label', this.empty);
      return;
    }
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(this.cells, px, py, pw, ph);
    const bin = m.bin || 1;
    const span = m.rows * bin;  // keyframes shown
    const yOf = (k) => py + ph - ((k - m.first_keyframe + bin / 2) / span) * ph;
    const xOf = (c) => px + ((c + 0.5) / m.cols) * pw;
    ctx.save();
    ctx.beginPath();
    ctx.rect(px, py, pw, ph);
    ctx.clip();
    if (m.prior && m.prior.active) {
      const y1 = yOf(m.prior.center + m.prior.sigma), y2 = yOf(m.prior.center - m.prior.sigma);
      ctx.fillStyle = 'rgba(76,194,255,0.16)';
      ctx.fillRect(px, y1, pw, y2 - y1);
      ctx.setLineDash([6, 4]);
      ctx.strokeStyle = 'rgba(76,194,255,0.9)';
      ctx.lineWidth = 1.5;
      for (const y of [y1, y2]) { ctx.beginPath(); ctx.moveTo(px, y); ctx.lineTo(px + pw, y); ctx.stroke(); }
      ctx.setLineDash([]);
    }
    if (m.best) {
      const v = m.best.velocity ?? 0;
      ctx.strokeStyle = m.best.localized ? '#3ccf7a' : '#ff5d5d';
      ctx.lineWidth = 2.5;
      ctx.beginPath();
      for (let c = 0; c < m.cols; c += 1) {
        const k = m.best.keyframe - v * (m.cols - 1 - c);
        if (c === 0) ctx.moveTo(xOf(c), yOf(k)); else ctx.lineTo(xOf(c), yOf(k));
      }
      ctx.stroke();
      ctx.fillStyle = '#fff';
      ctx.beginPath();
      ctx.arc(xOf(m.cols - 1), yOf(m.best.keyframe), 4.5, 0, 2 * Math.PI);
      ctx.fill();
    }
    ctx.restore();
    // axes
    ctx.fillStyle = '#8b98a8';
    ctx.font = '11px "DejaVu Sans", sans-serif';
    ctx.textAlign = 'right';
    const last = m.first_keyframe + span - 1;
    for (const k of ticks(m.first_keyframe, last, 5)) ctx.fillText(String(k), px - 6, yOf(k) + 4);
    ctx.textAlign = 'left';
    ctx.fillText('oldest', px, h - 8);
    ctx.textAlign = 'right';
    ctx.fillText('now →', px + pw, h - 8);
    ctx.textAlign = 'center';
    ctx.fillText(`observations (${m.cols})`, px + pw / 2, h - 8);
    ctx.save();
    ctx.translate(11, py + ph / 2);
    ctx.rotate(-Math.PI / 2);
    ctx.fillText('keyframe', 0, 0);
    ctx.restore();
    ctx.textAlign = 'left';
    if (m.best) {
      this.label.textContent = `keyframe ${m.best.keyframe} of ${m.route_size} · score ${m.best.score.toFixed(2)} · ` +
        (m.best.localized ? 'localized' : 'searching') + (m.prior && m.prior.active ? ' · prior on' : '') +
        experienceNote(m.best.experience);
    } else {
      this.label.textContent = 'no observation yet';
    }
    this.canvas.setAttribute('aria-label', `heatmap: ${this.label.textContent}`);
  }

  legend(ctx, x, y, w, h) {
    for (let i = 0; i < h; i += 1) {
      const [r, g, b] = heatRgb(1 - i / (h - 1));
      ctx.fillStyle = `rgb(${r},${g},${b})`;
      ctx.fillRect(x, y + i, w, 1);
    }
    ctx.fillStyle = '#8b98a8';
    ctx.font = '11px "DejaVu Sans", sans-serif';
    ctx.textAlign = 'left';
    for (const [v, t] of [[1, '1.0'], [0.5, '0.5'], [0, '0.0']]) ctx.fillText(t, x + w + 4, y + (1 - v) * (h - 1) + 4);
    ctx.save();
    ctx.translate(x - 5, y + h / 2);
    ctx.rotate(-Math.PI / 2);
    ctx.textAlign = 'center';
    ctx.fillText('score', 0, 0);
    ctx.restore();
  }
}

function ticks(lo, hi, n) {
  const step = Math.max(1, Math.ceil((hi - lo) / n / 5) * 5);
  const out = [];
  for (let k = Math.ceil(lo / step) * step; k <= hi; k += step) out.push(k);
  return out;
}
