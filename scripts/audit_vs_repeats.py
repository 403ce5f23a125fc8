#!/usr/bin/env python3
# The route audit against the repeats of `semvtr experiment --teach W --out DIR` (DIR/audit.json,
# teach.jsonl, results.json, trials/NNN.jsonl): python3 scripts/audit_vs_repeats.py DIR...
# Part 1: every localized observation whose keyframe is more than 60 keyframes from the true one.
# Is the true keyframe in a look-alike stretch whose `like` range holds the believed one?
import json, math, sys
def ang(a, b): return abs((a - b + 180) % 360 - 180)
for d in sys.argv[1:]:
    r = json.load(open(d + '/results.json')); a = json.load(open(d + '/audit.json'))
    kf = [json.loads(l) for l in open(d + '/teach.jsonl')]
    n = len(kf)
    looks = [f for f in a['findings'] if f['kind'] == 'look_alike']
    def nearest(p, lo, hi):
        best, bi = 1e9, -1
        for i in range(max(0, lo), min(n, hi)):
            q = kf[i]['pose']
            dd = math.hypot(q['x'] - p['x'], q['y'] - p['y']) + (0 if ang(q['yaw_deg'], p['yaw_deg']) < 45 else 5)
            if dd < best: best, bi = dd, i
        return bi, best
    fixes = wrong = covered = trials_wrong = 0
    wrong_places = []
    for ti, t in enumerate(r['trials']):
        ticks = [json.loads(l) for l in open(f"{d}/trials/{ti:03d}.jsonl")]
        x, _ = nearest(ticks[0]['pose'], 0, 100)
        had = False
        for tk in ticks:
            x, dist = nearest(tk['pose'], x - 20, x + 40)
            m = tk.get('match')
            if not m or not m.get('localized') or dist > 1.0: continue
            fixes += 1
            if abs(m['index'] - x) <= 60: continue
            wrong += 1; had = True
            ok = any(f['keyframes'][0] - 5 <= x <= f['keyframes'][1] + 5 and f['like'][0] - 5 <= m['index'] <= f['like'][1] + 5 for f in looks)
            covered += ok
            wrong_places.append((x, m['index'], ok))
        trials_wrong += had
    print(f"{d}: {len(r['trials'])} trials, {fixes} localized observations on the route, {wrong} wrong fixes (>60 keyframes off) in {trials_wrong} trials, {covered} of them inside a look-alike whose like range holds the believed keyframe")
    if wrong_places:
        import collections
        c = collections.Counter((x // 50 * 50, b // 50 * 50, ok) for x, b, ok in wrong_places)
        print('   (true, believed, covered) by 50s:', c.most_common(8))

# Part 2: where each wrong_end repeat ended (true keyframe, tracked from the start) and what the
# matcher believed, against the look-alike stretches.

def ang(a, b): return abs((a - b + 180) % 360 - 180)
for d in sys.argv[1:]:
    r = json.load(open(d + '/results.json')); a = json.load(open(d + '/audit.json'))
    kf = [json.loads(l) for l in open(d + '/teach.jsonl')]
    n = len(kf)
    looks = [f for f in a['findings'] if f['kind'] == 'look_alike']
    def nearest(p, lo=0, hi=None):
        hi = n if hi is None else hi
        best, bi = 1e9, -1
        for i in range(max(0, lo), min(n, hi)):
            q = kf[i]['pose']
            dd = math.hypot(q['x'] - p['x'], q['y'] - p['y']) + (0 if ang(q['yaw_deg'], p['yaw_deg']) < 45 else 5)
            if dd < best: best, bi = dd, i
        return bi, best
    for ti, t in enumerate(r['trials']):
        if t['outcome'] != 'wrong_end': continue
        ticks = [json.loads(l) for l in open(f"{d}/trials/{ti:03d}.jsonl")]
        x, _ = nearest(ticks[0]["pose"], 0, 100)
        for tk in ticks[1:]:
            x, _ = nearest(tk['pose'], x - 20, x + 40)
        gx, gd = nearest(ticks[-1]['pose'])
        believed = next((tk['keyframe'] for tk in reversed(ticks) if tk.get('keyframe') is not None), None)
        inside = [f for f in looks if f['keyframes'][0] - 5 <= x <= f['keyframes'][1] + 5]
        partner = [f for f in inside if believed is not None and f['like'][0] - 5 <= believed <= f['like'][1] + 5]
        print(f"{d} trial {ti}: {t['detail']!r}: ended at keyframe {x} (nearest overall {gx}, {gd:.2f} m), "
              f"matcher at {believed} of {n}; in look-alike {[(f['severity'], f['keyframes'], f['like']) for f in inside]}; "
              f"believed keyframe in its like range: {bool(partner)}")
