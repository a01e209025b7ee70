#!/usr/bin/python3
"""Check pictures of the human landmarks (docs/humans/faust_landmarks.png, scape_landmarks.png).

Needs Debian's python3-matplotlib (which brings python3-numpy); run it with the system Python:

  apt-get install -y python3-matplotlib
  /usr/bin/python3 scripts/tools/human_landmark_pictures.py [--data DIR] [--out DIR]

Each picture is a grid of a few poses of one set: top row seen from the front, bottom row from the
person's left, in the body's own frame (up = pelvis junction -> neck junction, forward = front arc
minus back arc of the neck junction ring), so that every pose is shown upright whatever the mesh's
global orientation. Mesh vertices are small points shaded by depth (near = dark); landmarks are
big and labelled: red = left_*, blue = right_*, green = head_top, magenta squares = junctions
(inside the body). Landmarks come from scripts/tools/human_landmarks.py (same ids, same data).
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import human_landmarks as hl  # noqa: E402

POSES = {
    'faust_a': ['tr_reg_080', 'tr_reg_081', 'tr_reg_084', 'tr_reg_093', 'tr_reg_097'],
    'scape_a': ['mesh058', 'mesh052', 'mesh063', 'mesh069', 'mesh071'],
}
SHORT = {'head_top': 'head_top', 'left_hand': 'L hand', 'right_hand': 'R hand',
         'left_foot': 'L foot', 'right_foot': 'R foot', 'neck_junction': 'neck J',
         'pelvis_junction': 'pelvis J'}


def colour(name):
    if name.startswith('left'):
        return '#d62728'
    if name.startswith('right'):
        return '#1f4fd6'
    if name == 'head_top':
        return '#2ca02c'
    return '#c000c0'


def body_frame(set_name, V, corres, pts, rings):
    up = np.asarray(pts['neck_junction'][1]) - np.asarray(pts['pelvis_junction'][1])
    up /= np.linalg.norm(up)
    info = rings['neck_junction']
    front = V[[corres[t] for t in info['front']]].mean(0)
    back = V[[corres[t] for t in info['back']]].mean(0)
    arc = front - back
    fw = arc - (arc @ up) * up
    fw /= np.linalg.norm(fw)
    left = np.cross(up, fw)
    return up, fw, left


def panel(ax, V, pts, right, up, toward, title):
    R = np.stack([right, up, toward])
    Q = V @ R.T
    order = np.argsort(Q[:, 2])  # far first
    z = Q[order, 2]
    shade = 0.75 - 0.6 * (z - z.min()) / max(z.max() - z.min(), 1e-9)
    ax.scatter(Q[order, 0], Q[order, 1], s=0.6, c=shade, cmap='gray', vmin=0, vmax=1,
               linewidths=0, rasterized=True)
    for name, (kind, p) in pts.items():
        q = R @ np.asarray(p)
        ax.scatter([q[0]], [q[1]], s=70 if kind == 'terminal' else 80,
                   marker='o' if kind == 'terminal' else 's', c=colour(name),
                   edgecolors='white', linewidths=0.8, zorder=5)
        ax.annotate(SHORT[name], (q[0], q[1]), xytext=(5, 3), textcoords='offset points',
                    fontsize=7, color=colour(name), zorder=6,
                    bbox=dict(boxstyle='round,pad=0.1', fc='white', ec='none', alpha=0.7))
    ax.set_aspect('equal')
    ax.set_title(title, fontsize=8)
    ax.set_xticks([])
    ax.set_yticks([])
    for side in ax.spines.values():
        side.set_visible(False)


def picture(data, set_name, stems, out_png):
    spec = hl.SETS[set_name]
    V0, _, c0 = hl.load(data, set_name, spec['reference'])
    rings = hl.reference_rings(set_name, V0, c0)
    fig, axs = plt.subplots(2, len(stems), figsize=(2.6 * len(stems), 7.4), dpi=90)
    for j, stem in enumerate(stems):
        vertices, _, corres = hl.load(data, set_name, stem)
        V = np.asarray(vertices)
        pts = hl.landmark_points(set_name, vertices, corres)
        up, fw, left = body_frame(set_name, V, corres, pts, rings)
        panel(axs[0, j], V, pts, left, up, fw, f'{stem}: front')
        panel(axs[1, j], V, pts, -fw, up, left, f'{stem}: from its left')
    fig.suptitle(f"{spec['title']}: landmarks from template ids (red = left, blue = right, "
                 f"squares = junctions inside the body)", fontsize=9)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    fig.savefig(out_png, pil_kwargs={'optimize': True})
    plt.close(fig)
    try:  # a 64-colour palette keeps the file small (Pillow comes with python3-matplotlib)
        from PIL import Image
        Image.open(out_png).convert('RGB').quantize(64).save(out_png, optimize=True)
    except ImportError:
        pass


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--data', default=hl.DEFAULT_DATA)
    parser.add_argument('--out', default=os.path.join(hl.REPO, 'docs', 'humans'))
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    for set_name, name in (('faust_a', 'faust'), ('scape_a', 'scape')):
        out = os.path.join(args.out, f'{name}_landmarks.png')
        picture(args.data, set_name, POSES[set_name], out)
        print(f'wrote {out} ({os.path.getsize(out) // 1024} kB)')


if __name__ == '__main__':
    main()
