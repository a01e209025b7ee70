#!/usr/bin/python3
"""Place the zoo's landmark ground truth and render one check picture per model.

Throwaway tool (python3-numpy, python3-matplotlib from Debian; call /usr/bin/python3):
  /usr/bin/python3 scripts/tools/zoo_landmarks.py MESH_DIR [model ...]
writes configs/zoo/landmarks/<id>.landmarks.json and docs/zoo/<id>.png.

Every pick below was made by looking at orthographic renders with the vertex ids of geodesic
extremities (local maxima of the edge-graph distance from the vertex nearest the centroid) and then
checked on the rendered check picture. Terminals are vertex ids (an extremity vertex, or the
vertex farthest along a direction inside a ball, 'ext'); junctions are centroids of a ring of
vertices cut from the body by a plane ('ring': seed point, plane normal, in-plane radius).
Each model also states its frame (up, forward) so that the script can assert that every left_*
landmark lies on the animal's own left (left = up x forward) and every fore foot is ahead of
the hind foot on the same side.
"""
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import zoo_mesh as zm  # noqa: E402

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..'))

# kind of every name
TERMINALS = {'nose', 'left_ear', 'right_ear', 'tail_tip', 'left_fore_foot', 'right_fore_foot',
             'left_hind_foot', 'right_hind_foot', 'left_horn', 'right_horn', 'nose_horn',
             'head', 'left_hand', 'right_hand', 'left_foot', 'right_foot'}
JUNCTIONS = {'front_junction', 'back_junction', 'head_junction', 'upper_junction', 'lower_junction'}


def ext(direction, seed, radius):
    return ('ext', direction, seed, radius)


def pt(p):
    return ('pt', p)


def ring(seed, normal, radius, half=None):
    return ('ring', seed, normal, radius, half)


MODELS = {
    'cow': dict(mesh='cow.off', up=[0, 1, 0], forward=[1, 0, 0], center=[0, 0, 0], lm={
        'nose': 1152, 'left_ear': 1439, 'right_ear': 2863, 'left_horn': 1294, 'right_horn': 2735,
        'tail_tip': 2334, 'left_fore_foot': 779, 'right_fore_foot': 2133,
        'left_hind_foot': 911, 'right_hind_foot': 2265,
        'front_junction': ring([0.17, 0.05, 0], [1, 0, 0], 0.2),
        'back_junction': ring([-0.33, 0.05, 0], [1, 0, 0], 0.2),
        'head_junction': ring([0.37, 0.22, 0], [1, -0.4, 0], 0.09)}),
    # sitting teddy bear: its arms are the fore feet; it has no snout, tail or other face feature, so
    # forward (+z) comes from its legs, which point forward; fore/hind order is vertical, not checked
    'bear': dict(mesh='bear.off', up=[0, 1, 0], forward=[0, 0, 1], center=[0, 0, 0],
                 fore_hind_check=False, lm={
        'left_ear': ext([0, 1, 0], [0.39, 0.85, 0], 0.12), 'right_ear': ext([0, 1, 0], [-0.39, 0.85, 0], 0.12),
        'left_fore_foot': 6415, 'right_fore_foot': 9930,
        'left_hind_foot': 8190, 'right_hind_foot': 4540,
        'front_junction': ring([0, 0.15, 0], [0, 1, 0], 0.32),
        'back_junction': ring([0, -0.45, 0], [0, 1, 0], 0.35),
        'head_junction': ring([0, 0.66, 0], [0, 1, 0], 0.3)}),
    # charging bull, head turned to its left (+z): both horns are at z > 0, the left one is the one
    # farther back (larger x); the left fore leg (attached on the +z shoulder, traced along a geodesic
    # path) crosses under the body so that its hoof lies at z < 0
    'bull': dict(mesh='bull.off', up=[0, 1, 0], forward=[-1, 0, 0], center=[0.01, 0.05, 0],
                 side_exempt=['right_horn', 'left_fore_foot'], lm={
        'nose': ext([0, -0.5, 1], [-0.33, 0.05, 0.25], 0.15),
        'left_horn': 5929, 'right_horn': 5926, 'tail_tip': 6193,
        'left_fore_foot': 22, 'right_fore_foot': 37, 'left_hind_foot': 114, 'right_hind_foot': 251,
        # Area centroid of the x = -0.15 cross-section: the ring's vertex centroid lay 0.019 from
        # the surface (docs/zoo_failures.md).
        'front_junction': pt([-0.15, 0.01683, -0.041998]),
        'back_junction': ring([0.25, 0.05, 0], [1, 0, 0], 0.2),
        'head_junction': ring([-0.31, 0.12, 0.16], [0, 1, 0], 0.1)}),
    'camel': dict(mesh='camel.off', up=[0, 1, 0], forward=[0, 0, 1], center=[0, 0, 0], lm={
        'nose': 5546, 'tail_tip': 512,
        'left_fore_foot': 9008, 'right_fore_foot': 9494, 'left_hind_foot': 8801, 'right_hind_foot': 9212,
        'front_junction': ring([0, 0.12, 0.15], [0, 0, 1], 0.2),
        'back_junction': ring([0, 0.12, -0.3], [0, 0, 1], 0.2),
        'head_junction': ring([0, 0.42, 0.42], [0, 0, 1], 0.06)}),
    # biped: stands on its hind legs (z up), small three-clawed arms are its fore feet
    'dino': dict(mesh='dino.off', up=[0, 0, 1], forward=[0, -1, 0], center=[0, 0, 0], lm={
        'nose': 1654, 'tail_tip': 1665,
        'left_fore_foot': 3619, 'right_fore_foot': 3612,
        'left_hind_foot': ext([0, 0, -1], [0.6, 0.35, -2], 0.5),
        'right_hind_foot': ext([0, 0, -1], [-0.6, 0.35, -2], 0.5),
        'front_junction': ring([0, -0.05, 0.05], [0, -1, 0.8], 0.6),
        'back_junction': ring([0, 0.7, -0.45], [0, -1, 0.5], 0.6),
        'head_junction': ring([0, -0.6, 1.65], [0, -1, 0], 0.35)}),
    'diplodocus': dict(mesh='diplodocus.off', up=[0, 1, 0], forward=[1, 0, 0], center=[0, 0, 0], lm={
        'nose': ext([1, -0.5, 0], [0.45, 0.42, 0.1], 0.06), 'tail_tip': 15655,
        'left_fore_foot': 22072, 'right_fore_foot': 3147, 'left_hind_foot': 22736, 'right_hind_foot': 7895,
        'front_junction': ring([0.15, -0.1, 0], [1, 0, 0], 0.15),
        'back_junction': ring([-0.2, -0.1, 0], [1, 0, 0], 0.15),
        'head_junction': ring([0.43, 0.44, 0.1], [1, 0, 0], 0.05)}),
    # circus elephant: left fore foot raised, left hind leg stretched back; the tail curls into a loop
    # fused with the rump (no tail tip); body midline at z ~ -0.12; the head is turned to its right,
    # the left ear is the flap spread horizontally above the left shoulder (its tip lies near the
    # body midline, hence exempt from the side test)
    'elephant': dict(mesh='elephant.off', up=[0, 1, 0], forward=[1, 0, 0], center=[0, -0.1, -0.12],
                     side_exempt=['left_ear'], lm={
        'nose': 2432, 'right_ear': 1261, 'left_ear': 55,
        'left_fore_foot': 1045, 'right_fore_foot': 932, 'left_hind_foot': 2199, 'right_hind_foot': 245,
        'front_junction': pt([0.03, -0.15, -0.1]),
        'back_junction': ring([-0.2, -0.1, -0.1], [1, 0, 0], 0.2, 0.03),
        'head_junction': ring([0.08, 0.0, 0.06], [0, 1, 0], 0.1)}),
    'triceratops': dict(mesh='triceratops.off', up=[0, 1, 0], forward=[1, 0, 0], center=[0, 0, 0], lm={
        'nose': ext([1, -0.3, 0], [6.8, -0.3, 0], 1.2), 'nose_horn': ext([0.5, 1, 0], [5.9, 0.6, 0], 0.8),
        'left_horn': 410, 'right_horn': 2317, 'tail_tip': 2149,
        'left_fore_foot': 1029, 'right_fore_foot': 1580, 'left_hind_foot': 852, 'right_hind_foot': 1724,
        'front_junction': ring([0.8, -0.5, 0], [1, 0, 0], 3),
        'back_junction': ring([-3.5, 0.5, 0], [1, 0, 0], 2.5, 0.2),
        'head_junction': ring([4.5, 0.5, 0], [1, 0, 0], 1.5)}),
    'man': dict(mesh='man.off', up=[0, 0, 1], forward=[0, -1, 0], center=[0, 0, 0], lm={
        'head': 3871, 'left_hand': 11989, 'right_hand': 8645, 'left_foot': 16999, 'right_foot': 14544,
        'upper_junction': ring([-0.03, -0.03, 0.3], [0, 0, 1], 0.12),
        'lower_junction': ring([0, -0.03, -0.02], [0, 0, 1], 0.09)}),
    'homer': dict(mesh='homer.off', up=[0, 1, 0], forward=[0, 0, 1], center=[0, 0, 0], lm={
        'head': 2238, 'left_hand': 138, 'right_hand': 340, 'left_foot': 4088, 'right_foot': 4854,
        'upper_junction': ring([0, 0.1, 0], [0, 1, 0], 0.15),
        'lower_junction': ring([0, -0.2, 0], [0, 1, 0], 0.15)}),
    'armadillo': dict(mesh='armadillo.off', up=[0, 1, 0], forward=[0, 0, -1], center=[0, 0, 0], lm={
        'head': ext([0, 1, -0.3], [0, 75, -10], 20), 'left_ear': 3819, 'right_ear': 5459, 'tail_tip': 9793,
        'left_hand': 1, 'right_hand': 969, 'left_foot': 15759, 'right_foot': 16958,
        # Area centroid of the y = 55 cross-section: the ring's vertex centroid lay 2.3 from the
        # chest surface (docs/zoo_failures.md).
        'upper_junction': pt([-1.809901, 55.0, 3.274961]),
        'lower_junction': ring([0, 10, 10], [0, 1, 0], 40, 1.5)}),
}


def resolve(V, F, spec, diag):
    if isinstance(spec, (int, np.integer)):
        return int(spec), V[int(spec)]
    kind = spec[0]
    if kind == 'ext':
        _, d, seed, r = spec
        d = np.asarray(d, float) / np.linalg.norm(d)
        sel = np.nonzero(np.linalg.norm(V - np.asarray(seed, float), axis=1) < r)[0]
        if len(sel) == 0:
            raise ValueError(f'ext spec {spec}: no vertex within the ball')
        i = int(sel[np.argmax(V[sel] @ d)])
        return i, V[i]
    if kind == 'pt':  # a point placed by hand (inside check below)
        return None, np.asarray(spec[1], float)
    if kind == 'ring':
        _, seed, n, r, half = spec
        seed = np.asarray(seed, float)
        n = np.asarray(n, float) / np.linalg.norm(n)
        half = half if half is not None else 0.006 * diag
        rel = V - seed
        h = rel @ n
        inplane = np.linalg.norm(rel - np.outer(h, n), axis=1)
        sel = (np.abs(h) < half) & (inplane < r)
        if sel.sum() < 6:
            raise ValueError(f'ring spec {spec}: only {sel.sum()} vertices in the slab')
        return None, V[sel].mean(0)
    raise ValueError(f'unknown spec {spec}')


def check_sides(name, model, placed, V):
    up = np.asarray(model['up'], float)
    fw = np.asarray(model['forward'], float)
    left = np.cross(up, fw)
    left /= np.linalg.norm(left)
    c = np.asarray(model.get('center', V.mean(0)), float)
    problems = []
    for n, (_, p) in placed.items():
        s = (p - c) @ left
        if n in model.get('side_exempt', ()):
            continue
        if n.startswith('left_') and s <= 0:
            problems.append(f'{n} is on the right (side {s:.4f})')
        if n.startswith('right_') and s >= 0:
            problems.append(f'{n} is on the left (side {s:.4f})')
    for side in ('left', 'right') if model.get('fore_hind_check', True) else ():
        f, h = placed.get(f'{side}_fore_foot'), placed.get(f'{side}_hind_foot')
        if f is not None and h is not None and (f[1] - h[1]) @ fw <= 0:
            problems.append(f'{side} fore foot is not ahead of the hind foot')
    return problems


def render_check(mid, model, V, F, placed, out_png, stats):
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    up = np.asarray(model['up'], float)
    fw = np.asarray(model['forward'], float)
    left = np.cross(up, fw)
    # camera frames in the model's own frame: side view from its left, front view, top view
    def frame(right, upv):
        right = np.asarray(right, float); upv = np.asarray(upv, float)
        return np.stack([right, upv, np.cross(right, upv)])
    views = [('from its left', frame(-fw, up)), ('from its front', frame(left, up)),
             ('from above (front up)', frame(-left, fw))]
    fig, axs = plt.subplots(1, 3, figsize=(13, 4.6), dpi=80)
    for ax, (title, R) in zip(axs, views):
        zm.render(ax, V, F, R, title)
        for n, (vi, p) in placed.items():
            q = R @ p
            col = 'red' if n.startswith('left') else ('blue' if n.startswith('right') else
                                                      ('green' if n in JUNCTIONS else 'black'))
            mk = 'o' if n in TERMINALS else 's'
            ax.plot(q[0], q[1], mk, color=col, ms=5, mec='white', mew=0.6)
            ax.annotate(n, (q[0], q[1]), fontsize=7, color=col, xytext=(3, 3),
                        textcoords='offset points')
    fig.suptitle(f"{mid}: {stats['nv']} vertices; red = left, blue = right, green squares = junctions",
                 fontsize=9)
    fig.tight_layout()
    fig.canvas.draw()
    from PIL import Image
    img = Image.fromarray(np.asarray(fig.canvas.buffer_rgba())[:, :, :3])
    plt.close(fig)
    # a 64-colour palette keeps the check pictures small (< 150 KB)
    img.quantize(colors=64, method=Image.Quantize.MEDIANCUT).save(out_png, optimize=True)


def main():
    mesh_dir = sys.argv[1]
    ids = sys.argv[2:] or list(MODELS)
    os.makedirs(os.path.join(REPO, 'configs/zoo/landmarks'), exist_ok=True)
    os.makedirs(os.path.join(REPO, 'docs/zoo'), exist_ok=True)
    bad = 0
    for mid in ids:
        model = MODELS[mid]
        V, F = zm.load_off(os.path.join(mesh_dir, model['mesh']))
        st = zm.stats(V, F)
        placed = {n: resolve(V, F, s, st['diag']) for n, s in model['lm'].items()}
        problems = check_sides(mid, model, placed, V)
        for n, (vi, p) in placed.items():
            if n in JUNCTIONS and not zm.inside(V, F, p):
                problems.append(f'{n} junction point is outside the mesh')
        entries = []
        for n, (vi, p) in placed.items():
            kind = 'terminal' if n in TERMINALS else 'junction'
            e = {'name': n, 'kind': kind}
            if kind == 'terminal':
                e['vertex'] = vi
            else:
                e['point'] = [round(float(x), 6) + 0.0 for x in p]
            entries.append(e)
        doc = {'format': 'evbatch.landmarks.v1', 'model': mid, 'mesh': model['mesh'],
               'source': 'placed by hand on rendered views (scripts/tools/zoo_landmarks.py); '
                         'terminals are vertex ids, junctions ring centroids',
               'landmarks': entries}
        path = os.path.join(REPO, 'configs/zoo/landmarks', f'{mid}.landmarks.json')
        with open(path, 'w') as f:
            f.write('{\n')
            f.write(f'  "format": "{doc["format"]}",\n  "model": "{mid}",\n  "mesh": "{model["mesh"]}",\n')
            f.write(f'  "source": {json.dumps(doc["source"])},\n  "landmarks": [\n')
            f.write(',\n'.join('    ' + json.dumps(e) for e in entries))
            f.write('\n  ]\n}\n')
        render_check(mid, model, V, F, placed, os.path.join(REPO, 'docs/zoo', f'{mid}.png'), st)
        print(mid, st['nv'], 'landmarks', len(entries), 'problems:', problems or 'none')
        bad += len(problems)
    sys.exit(1 if bad else 0)


if __name__ == '__main__':
    main()
