#!/usr/bin/env python3
# The route audit against the repeats of `semvtr experiment --teach W --out DIR` (DIR/audit.json,
# teach.jsonl, results.json, trials/NNN.jsonl): python3 scripts/audit_vs_repeats.py DIR...
# Part 1: every localized observation whose keyframe is more than 60 keyframes from the true one.
# Is the true keyframe in a look-alike stretch whose `like` range holds the believed one?
# Part 2: where each wrong_end repeat ended (true keyframe, tracked from the start) and what the
# matcher believed, against the look-alike stretches.
import collections, json, math, sys


def ang(a, b): return abs((a - b + 180) % 360 - 180)


class Run:
    def __init__(self, d):
        self.dir = d
        self.results = json.load(open(d + '/results.json'))
        self.kf = [json.loads(l) for l in open(d + '/teach.jsonl')]
        self.looks = [f for f in json.load(open(d + '/audit.json'))['findings'] if f['kind'] == 'look_alike']

    def ticks(self, ti):
        return [json.loads(l) for l in open(f"{self.dir}/trials/{ti:03d}.jsonl")]

    # The taught keyframe in [lo, hi) nearest to pose p (5 m more when facing another way).
    def nearest(self, p, lo=0, hi=None):
        hi = len(self.kf) if hi is None else hi
        best, bi = 1e9, -1
        for i in range(max(0, lo), min(len(self.kf), hi)):
            q = self.kf[i]['pose']
            dd = math.hypot(q['x'] - p['x'], q['y'] - p['y']) + (0 if ang(q['yaw_deg'], p['yaw_deg']) < 45 else 5)
            if dd < best: best, bi = dd, i
        return bi, best

    # The true keyframe of each tick, followed from the start along the route, with its distance.
    def track(self, ticks):
        x, _ = self.nearest(ticks[0]['pose'], 0, 100)
        for tk in ticks:
            x, dist = self.nearest(tk['pose'], x - 20, x + 40)
            yield tk, x, dist

    def inside(self, x):
        return [f for f in self.looks if f['keyframes'][0] - 5 <= x <= f['keyframes'][1] + 5]


def in_like(f, k): return k is not None and f['like'][0] - 5 <= k <= f['like'][1] + 5


def wrong_fixes(run):
    fixes = wrong = covered = trials_wrong = 0
    wrong_places = []
    for ti, _ in enumerate(run.results['trials']):
        had = False
        for tk, x, dist in run.track(run.ticks(ti)):
            m = tk.get('match')
            if not m or not m.get('localized') or dist > 1.0: continue
            fixes += 1
            if abs(m['index'] - x) <= 60: continue
            wrong += 1; had = True
            ok = any(in_like(f, m['index']) for f in run.inside(x))
            covered += ok
            wrong_places.append((x, m['index'], ok))
        trials_wrong += had
    print(f"{run.dir}: {len(run.results['trials'])} trials, {fixes} localized observations on the route, {wrong} wrong fixes "
          f"(>60 keyframes off) in {trials_wrong} trials, {covered} of them inside a look-alike whose like range holds the believed keyframe")
    if wrong_places:
        c = collections.Counter((x // 50 * 50, b // 50 * 50, ok) for x, b, ok in wrong_places)
        print('   (true, believed, covered) by 50s:', c.most_common(8))


def wrong_ends(run):
    for ti, t in enumerate(run.results['trials']):
        if t['outcome'] != 'wrong_end': continue
        ticks = run.ticks(ti)
        x = list(run.track(ticks))[-1][1]
        gx, gd = run.nearest(ticks[-1]['pose'])
        believed = next((tk['keyframe'] for tk in reversed(ticks) if tk.get('keyframe') is not None), None)
        inside = run.inside(x)
        print(f"{run.dir} trial {ti}: {t['detail']!r}: ended at keyframe {x} (nearest overall {gx}, {gd:.2f} m), "
              f"matcher at {believed} of {len(run.kf)}; in look-alike {[(f['severity'], f['keyframes'], f['like']) for f in inside]}; "
              f"believed keyframe in its like range: {any(in_like(f, believed) for f in inside)}")


runs = [Run(d) for d in sys.argv[1:]]
for run in runs: wrong_fixes(run)
for run in runs: wrong_ends(run)
