// The matched keyframe: the current frame (left) and the taught keyframe's thumbnail (right),
// with their objects and a line joining each matched pair, coloured by the pair's score.
import { $, fitCanvas, drawBox, scoreColor, classColor, objectLabel, experienceNote } from '../util.js';

export class MatchView {
  constructor(conn, cameraImg) {
    this.conn = conn;
    this.cameraImg = cameraImg;
    this.canvas = $('match-canvas');
    this.label = $('match-label');
    this.camera = { width_px: 856, height_px: 480 };
    this.msg = null;
    this.thumbs = new Map();  // url -> Image, the last few
    new ResizeObserver(() => this.draw()).observe(this.canvas);
    this.draw();
  }

  setCamera(camera) { if (camera && camera.width_px) this.camera = camera; }

  clear() { this.msg = null; this.draw(); this.listPairs(); }

  listPairs() {
    const m = this.msg, list = $('match-pairs');
    if (!m || m.keyframe === null || m.keyframe === undefined) { list.replaceChildren(); return; }
    const items = (m.pairs || []).map((p) => {
      const a = m.current?.[p.current], b = m.taught?.[p.taught];
      const li = document.createElement('li');
      li.style.color = scoreColor(p.score);
      li.textContent = `${a?.class_name ?? '?'} ↔ ${b?.class_name ?? '?'}  ${p.score.toFixed(2)}`;
      return li;
    });
    list.replaceChildren(...items);
  }

  onMatch(msg) {
    this.msg = msg;
    this.listPairs();
    if (msg.thumbnail && msg.keyframe !== null && msg.keyframe !== undefined) this.thumbnail(msg.thumbnail);
    this.draw();
  }

  thumbnail(path) {
    const url = this.conn.resolve(path);
    let img = this.thumbs.get(url);
    if (!img) {
      img = new Image();
      img.onload = () => this.draw();
      img.src = url;
      this.thumbs.set(url, img);
      if (this.thumbs.size > 8) this.thumbs.delete(this.thumbs.keys().next().value);
    }
    return img;
  }

  draw() {
    const aspect = (2 * this.camera.width_px + 12) / this.camera.height_px;
    const { ctx, w, h } = fitCanvas(this.canvas, aspect);
    ctx.clearRect(0, 0, w, h);
    const gap = 12, pw = (w - gap) / 2, ph = h;
    const sx = pw / this.camera.width_px, sy = ph / this.camera.height_px;
    const m = this.msg;
    if (!m) {
      this.label.textContent = '';
      this.noMatch(ctx, 0, w, h, 'not relocalizing');
      ctx.fillStyle = '#5d6b7b';
      ctx.font = '12px "DejaVu Sans", sans-serif';
      ctx.textAlign = 'center';
      ctx.fillText('the matched keyframe shows here while repeating', w / 2, h / 2 + 26);
      ctx.textAlign = 'left';
      return;
    }
    // left: now
    ctx.fillStyle = '#000';
    ctx.fillRect(0, 0, pw, ph);
    ctx.fillRect(pw + gap, 0, pw, ph);
    if (this.cameraImg.complete && this.cameraImg.naturalWidth) {
      try { ctx.drawImage(this.cameraImg, 0, 0, pw, ph); } catch { /* stream between frames */ }
    }
    this.caption(ctx, 'now', 4, 14);
    const current = m.current || [], taught = m.taught || [];
    for (const o of current) drawBox(ctx, o.box, sx, sy, classColor(o.class_name), objectLabel(o));
    if (m.keyframe === null || m.keyframe === undefined) {
      this.label.textContent = 'no match';
      this.noMatch(ctx, pw + gap, pw, ph, 'no match');
      return;
    }
    this.label.textContent = `keyframe ${m.keyframe} · score ${(m.score ?? 0).toFixed(2)}` +
      (m.localized ? '' : ' · not localized') + experienceNote(m.experience);
    const img = m.thumbnail ? this.thumbnail(m.thumbnail) : null;
    ctx.save();
    ctx.translate(pw + gap, 0);
    if (img && img.complete && img.naturalWidth) ctx.drawImage(img, 0, 0, pw, ph);
    for (const o of taught) drawBox(ctx, o.box, sx, sy, classColor(o.class_name), o.class_name ?? '');
    ctx.restore();
    this.caption(ctx, `taught #${m.keyframe}`, pw + gap + 4, 14);
    if (!(m.pairs || []).length) this.noMatch(ctx, pw + gap, pw, ph, 'no object matched', true);
    for (const p of m.pairs || []) {
      const a = current[p.current], b = taught[p.taught];
      if (!a || !b) continue;
      const [ax, ay] = center(a.box, sx, sy), [bx, by] = center(b.box, sx, sy);
      ctx.save();
      ctx.strokeStyle = scoreColor(p.score);
      ctx.lineWidth = 1.5 + 2.5 * Math.max(0, Math.min(1, p.score));
      ctx.beginPath();
      ctx.moveTo(ax, ay);
      ctx.lineTo(bx + pw + gap, by);
      ctx.stroke();
      ctx.fillStyle = scoreColor(p.score);
      for (const [x, y] of [[ax, ay], [bx + pw + gap, by]]) {
        ctx.beginPath(); ctx.arc(x, y, 4, 0, 2 * Math.PI); ctx.fill();
      }
      ctx.restore();
    }
  }

  caption(ctx, text, x, y) {
    ctx.font = 'bold 11px "DejaVu Sans", sans-serif';
    ctx.fillStyle = 'rgba(0,0,0,.6)';
    ctx.fillRect(x - 2, y - 11, ctx.measureText(text).width + 6, 15);
    ctx.fillStyle = '#dde5ee';
    ctx.fillText(text, x + 1, y);
  }

  noMatch(ctx, x, w, h, text, subtle = false) {
    ctx.save();
    ctx.fillStyle = subtle ? 'rgba(0,0,0,.35)' : 'rgba(21,27,35,.9)';
    if (!subtle) ctx.fillRect(x, 0, w, h);
    ctx.font = `bold ${subtle || w > 500 ? 13 : 16}px "DejaVu Sans", sans-serif`;
    ctx.fillStyle = subtle ? '#f0b429' : '#8b98a8';
    ctx.textAlign = 'center';
    ctx.fillText(text, x + w / 2, subtle ? h - 12 : h / 2 + 6);
    ctx.restore();
  }
}

function center(box, sx, sy) {
  return [((box[0] + box[2]) / 2) * sx, ((box[1] + box[3]) / 2) * sy];
}
