// Live camera: the MJPEG stream in an <img>, the detections drawn over it on a canvas.
import { $, fitCanvas, drawBox, classColor, objectLabel } from '../util.js';

const STALE_MS = 1500;  // detections older than this are no longer drawn

export class CameraView {
  constructor(conn) {
    this.conn = conn;
    this.img = $('camera-img');
    this.canvas = $('camera-overlay');
    this.empty = $('camera-empty');
    this.toggle = $('overlay-toggle');
    this.camera = { width_px: 856, height_px: 480 };
    this.detections = null;
    this.receivedAt = 0;
    this.retryTimer = null;
    this.img.addEventListener('load', () => { this.empty.hidden = true; this.img.classList.remove('broken'); });
    this.img.addEventListener('error', () => this.retryLater());
    this.toggle.addEventListener('change', () => this.draw());
    new ResizeObserver(() => this.draw()).observe(this.canvas);
    // A multipart image does not always fire 'load': look at whether a frame arrived.
    setInterval(() => { this.empty.hidden = Boolean(this.img.getAttribute('src') && this.img.naturalWidth); }, 500);
    setInterval(() => { if (this.detections && Date.now() - this.receivedAt > STALE_MS) this.draw(); }, 500);
  }

  setCamera(camera) {
    if (!camera || !camera.width_px) return;
    this.camera = camera;
    $('camera-wrap').style.aspectRatio = `${camera.width_px} / ${camera.height_px}`;
  }

  // (Re)opens the video stream: after every (re)connection, since a restart ends it.
  play() {
    clearTimeout(this.retryTimer);
    this.img.classList.remove('broken');
    this.img.src = this.conn.videoUrl();
  }

  retryLater() {
    this.empty.hidden = false;
    this.img.classList.add('broken');
    clearTimeout(this.retryTimer);
    this.retryTimer = setTimeout(() => { if (this.conn.connected) this.play(); }, 2000);
  }

  stopVideo() {
    this.empty.hidden = false;
    this.img.removeAttribute('src');
    this.detections = null;
    this.draw();
  }

  onDetections(msg) {
    if (msg.camera) this.setCamera(msg.camera);
    this.detections = msg.objects || [];
    this.receivedAt = Date.now();
    this.draw();
  }

  draw() {
    const { ctx, w, h } = fitCanvas(this.canvas);
    ctx.clearRect(0, 0, w, h);
    if (!this.toggle.checked || !this.detections || Date.now() - this.receivedAt > STALE_MS) return;
    const sx = w / this.camera.width_px, sy = h / this.camera.height_px;
    for (const o of this.detections) {
      const kept = o.kept !== false;
      drawBox(ctx, o.box, sx, sy, kept ? classColor(o.class_name) : '#8b98a8', objectLabel(o), !kept);
    }
  }
}
