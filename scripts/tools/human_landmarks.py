#!/usr/bin/env python3
"""Landmark ground truth (evbatch.landmarks.v1) for the human sets FAUST_a and SCAPE_a.

Standard-library Python 3 only. From the repository root:

  python3 scripts/tools/human_landmarks.py            # writes configs/humans/landmarks/*.json
  python3 scripts/tools/human_landmarks.py --stats    # also prints mesh checks and sanity figures
  python3 scripts/tools/human_landmarks.py --check    # validates all inputs, writes nothing

Data (--data, default ../shared/datasets/humans next to the repository): <set>/meshes/<stem>.off
and <set>/corres/<stem>.vts, where line t of a .vts file holds the 1-based index of the mesh vertex
that corresponds to template vertex t (FAUST_a: 6890 lines, SMPL topology; SCAPE_a: 12500 lines,
the SCAPE template). Every landmark below is chosen once as template vertex ids and carried to each
mesh through its .vts file:

- a terminal is one template vertex: its point is the position of the mesh vertex it maps to;
- a junction is a ring of template vertices around the body: its point is the mean of the mapped
  positions, which lies inside the body (checked with --stats on all 40 meshes).

How the ids were chosen (docs/humans.md has the pictures and the measured figures):
- terminals: among the template vertices of a limb, the one that is an extremity on all poses:
  largest median (over the 20 meshes) edge-graph geodesic distance from a vertex on the belly
  (hands, feet), or for the head the crown (highest point of an upright head, between the forehead
  top and the back-of-head extremity); checked on rendered pictures;
- junction rings: on a reference mesh of the set (FAUST tr_reg_080, SCAPE mesh058, both standing),
  the template vertices in a 2.4 cm slab across the torso (shoulder-joint height for the neck
  junction, hip-joint height, about 5 cm above the crotch, for the pelvis junction), limited
  sideways so that the arms and hands are excluded, thinned to one vertex per 15 degree sector
  around the slab centre so that dense and sparse parts of the mesh weigh alike.
Left/right are the person's own: left = up x forward (forward = where the face and toes point);
FAUST: up +y, forward +z, left +x; SCAPE (reference mesh058): up +x, forward +y, left +z.
"""
import argparse
import heapq
import json
import math
import os
import sys

REPO = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..'))
DEFAULT_DATA = os.path.normpath(os.path.join(REPO, '..', 'shared', 'datasets', 'humans'))
DEFAULT_OUT = os.path.join(REPO, 'configs', 'humans', 'landmarks')

# Output order of the landmarks (same names in both sets).
NAMES = ['head_top', 'left_hand', 'right_hand', 'left_foot', 'right_foot',
         'neck_junction', 'pelvis_junction']
TERMINALS = NAMES[:5]

SETS = {
    'faust_a': {
        'title': 'FAUST_a',
        'class': 'faust',
        'template': 'SMPL-topology template',
        'template_size': 6890,
        'stems': ['tr_reg_%03d' % i for i in range(80, 100)],
        # 080-089: one person (female) in ten poses, 090-099: another (male).
        'subjects': {'tr_reg_08x': ['tr_reg_%03d' % i for i in range(80, 90)],
                     'tr_reg_09x': ['tr_reg_%03d' % i for i in range(90, 100)]},
        'landmarks': {
            # crown of the head: the topmost vertex of tr_reg_080/082/084/086/088 and of the
            # head axis on both people (the usual SMPL "head top" vertex)
            'head_top': [411],
            # tip of the left / right middle finger
            'left_hand': [2445],
            'right_hand': [5905],
            # tip of the left / right big toe (the end of the foot, farthest along the leg)
            'left_foot': [3216],
            'right_foot': [6617],
            # ring around the upper chest and upper back at shoulder-joint height (y = 0.35 on
            # tr_reg_080, between the armpits at ~0.28 and the shoulder tops at ~0.42), arms cut
            # off (|x - 0.05| < 0.115); sectors at the sides are empty (front and back arcs)
            'neck_junction': [6402, 6397, 6393, 6430, 4215, 729, 728, 623, 595, 2852, 6313, 4083,
                              4111, 4110, 4093, 4162, 4981],
            # ring around the hips and buttocks at hip-joint height (y = 0.01 on tr_reg_080, the
            # crotch is at ~ -0.05), hands cut off (|x - 0.05| < 0.18)
            'pelvis_junction': [4801, 6504, 6516, 6519, 6560, 6561, 882, 883, 3104, 1263, 1477,
                                3475, 912, 1206, 1338, 4814, 4691, 4401, 6873, 4802],
        },
        # --stats only: the reference mesh and its frame (front/back arcs and lateral ends of
        # the rings are taken from it), a belly vertex (source of the geodesic extremity check)
        'reference': 'tr_reg_080', 'up': (0.0, 1.0, 0.0), 'forward': (0.0, 0.0, 1.0),
        'belly': 4346,
    },
    'scape_a': {
        'title': 'SCAPE_a',
        'class': 'scape',
        'template': 'SCAPE template',
        'template_size': 12500,
        'stems': ['mesh%03d' % i for i in range(52, 72)],
        'subjects': {'all': ['mesh%03d' % i for i in range(52, 72)]},
        'landmarks': {
            # crown of the head: between the forehead top (12360, top of the head axis) and the
            # back-of-head geodesic extremity (12478); at most 1 cm below the top of the head in
            # the upright poses mesh057, mesh062, mesh066, mesh067 (0.6, 0.3, 0.0, 0.8 cm)
            'head_top': [12465],
            # end of the left / right fist (the hands are closed), farthest along the arm
            'left_hand': [5326],
            'right_hand': [4870],
            # tip of the left / right foot (toes)
            'left_foot': [105],
            'right_foot': [10],
            # ring around the upper chest and upper back at shoulder-joint height (x = 0.40 on
            # mesh058, between the armpits at ~0.33 and the shoulder tops at ~0.47), arms cut off
            # (|z| < 0.12); front and back arcs
            'neck_junction': [10124, 10135, 10107, 10244, 10182, 10097, 10169, 9359, 8978, 9305,
                              9185, 9027, 9183, 9215, 9236, 9573],
            # ring around the hips and buttocks at hip-joint height (x = 0.05 on mesh058, the
            # crotch is at ~0.0), hands cut off (|z| < 0.15)
            'pelvis_junction': [4607, 4629, 4604, 4636, 4645, 4727, 4733, 4657, 4756, 4710, 4658,
                                4677, 4647, 4639, 4695, 4771, 4718, 4722, 4701, 4721, 4795, 4735,
                                4686],
        },
        'reference': 'mesh058', 'up': (1.0, 0.0, 0.0), 'forward': (0.0, 1.0, 0.0),
        'belly': 5158,
    },
}


class DataError(Exception):
    """An input file that is missing or malformed; the message names the file."""


# ---------------------------------------------------------------------------------------------
# Reading


def read_off(path):
    """Vertices [(x, y, z)] and triangles [(a, b, c)] (0-based) of an OFF file; polygons with more
    than three corners are fanned into triangles."""
    try:
        with open(path, encoding='ascii', errors='strict') as stream:
            text = stream.read()
    except FileNotFoundError:
        raise DataError(f'{path}: mesh file not found') from None
    except (OSError, UnicodeDecodeError) as error:
        raise DataError(f'{path}: cannot read mesh: {error}') from None
    tokens = []
    for line in text.splitlines():
        tokens.extend(line.split('#', 1)[0].split())
    if not tokens or tokens[0] != 'OFF':
        first = tokens[0] if tokens else None
        raise DataError(f'{path}: not a plain OFF file (first word {first!r})')
    rest = tokens[1:]
    try:
        nv, nf = int(rest[0]), int(rest[1])
        int(rest[2])
    except (IndexError, ValueError):
        raise DataError(f'{path}: bad OFF counts line (expected "vertices faces edges")') from None
    if nv <= 0 or nf <= 0:
        raise DataError(f'{path}: OFF header announces {nv} vertices and {nf} faces')
    k = 3
    if len(rest) < k + 3 * nv:
        raise DataError(f'{path}: file ends inside the vertex list ({nv} vertices announced)')
    vertices = []
    try:
        for i in range(nv):
            x, y, z = float(rest[k]), float(rest[k + 1]), float(rest[k + 2])
            if not all(math.isfinite(c) for c in (x, y, z)):
                raise ValueError('non-finite coordinate')
            vertices.append((x, y, z))
            k += 3
    except ValueError as error:
        raise DataError(f'{path}: vertex {i}: {error}') from None
    triangles = []
    for f in range(nf):
        try:
            n = int(rest[k])
            corners = [int(c) for c in rest[k + 1:k + 1 + n]]
        except (IndexError, ValueError):
            raise DataError(f'{path}: face {f}: malformed or file ends early') from None
        if n < 3 or len(corners) != n:
            raise DataError(f'{path}: face {f}: {n} corners')
        for c in corners:
            if not 0 <= c < nv:
                raise DataError(f'{path}: face {f}: vertex index {c} out of range (0..{nv - 1})')
        for j in range(1, n - 1):
            triangles.append((corners[0], corners[j], corners[j + 1]))
        k += 1 + n
    return vertices, triangles


def read_vts(path, template_size, vertex_count):
    """0-based mesh vertex index for every template vertex (one 1-based index per line)."""
    try:
        with open(path, encoding='ascii', errors='strict') as stream:
            lines = stream.read().splitlines()
    except FileNotFoundError:
        raise DataError(f'{path}: correspondence file not found') from None
    except (OSError, UnicodeDecodeError) as error:
        raise DataError(f'{path}: cannot read correspondence: {error}') from None
    while lines and not lines[-1].strip():
        lines.pop()
    if len(lines) != template_size:
        raise DataError(f'{path}: {len(lines)} lines, expected {template_size} '
                        f'(one per template vertex)')
    indices = []
    for t, line in enumerate(lines):
        try:
            value = int(line.strip())
        except ValueError:
            raise DataError(f'{path}: line {t + 1}: not an integer: {line.strip()!r}') from None
        if not 1 <= value <= vertex_count:
            raise DataError(f'{path}: line {t + 1}: vertex index {value} out of range '
                            f'(1..{vertex_count}, the mesh has {vertex_count} vertices)')
        indices.append(value - 1)
    return indices


def load(data, set_name, stem):
    spec = SETS[set_name]
    mesh_path = os.path.join(data, set_name, 'meshes', stem + '.off')
    vts_path = os.path.join(data, set_name, 'corres', stem + '.vts')
    vertices, triangles = read_off(mesh_path)
    corres = read_vts(vts_path, spec['template_size'], len(vertices))
    return vertices, triangles, corres


# ---------------------------------------------------------------------------------------------
# Landmarks


def mean(points):
    n = len(points)
    return tuple(sum(p[i] for p in points) / n for i in range(3))


def landmark_points(set_name, vertices, corres):
    """name -> (kind, point) for one mesh."""
    out = {}
    for name in NAMES:
        ids = SETS[set_name]['landmarks'][name]
        kind = 'terminal' if name in TERMINALS else 'junction'
        out[name] = (kind, mean([vertices[corres[t]] for t in ids]))
    return out


def number(x):
    """Six decimals, written like the SMAL_r files (shortest form of the rounded value)."""
    r = round(x, 6)
    if r == 0:
        r = 0.0  # no "-0.0"
    return repr(r)


def landmarks_json(set_name, stem, points):
    spec = SETS[set_name]
    source = (f"{spec['title']} dense template map (corres/{stem}.vts); landmarks chosen once as "
              f"{spec['template']} vertex ids, junctions = centroids of template-vertex rings "
              f"(scripts/tools/human_landmarks.py)")
    rows = []
    for name in NAMES:
        kind, p = points[name]
        rows.append('    {"name": %s, "kind": %s, "point": [%s]}'
                    % (json.dumps(name), json.dumps(kind), ', '.join(number(c) for c in p)))
    return ('{\n'
            '  "format": "evbatch.landmarks.v1",\n'
            f'  "model": {json.dumps(stem)},\n'
            f'  "mesh": {json.dumps(stem + ".off")},\n'
            f'  "source": {json.dumps(source)},\n'
            '  "landmarks": [\n' + ',\n'.join(rows) + '\n  ]\n}\n')


def check_ids():
    for set_name, spec in SETS.items():
        if sorted(spec['landmarks']) != sorted(NAMES):
            raise AssertionError(f'{set_name}: landmark names differ from {NAMES}')
        for name, ids in spec['landmarks'].items():
            if not ids or len(set(ids)) != len(ids):
                raise AssertionError(f'{set_name}/{name}: empty or repeated template ids')
            for t in ids:
                if not 0 <= t < spec['template_size']:
                    raise AssertionError(f'{set_name}/{name}: template id {t} out of range')
            if name in TERMINALS and len(ids) != 1:
                raise AssertionError(f'{set_name}/{name}: a terminal is one template vertex')


# ---------------------------------------------------------------------------------------------
# Checks (--stats): mesh topology, geodesic and geometric sanity figures


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def norm(a):
    return math.sqrt(dot(a, a))


def unit(a):
    n = norm(a)
    return (a[0] / n, a[1] / n, a[2] / n)


def mesh_check(vertices, triangles):
    """Counts as in core/mesh check_mesh: boundary / non-manifold edges, non-manifold vertices,
    duplicate triangles, components (triangles sharing a vertex), Euler characteristic."""
    edges = {}
    directed = {}
    for f, (a, b, c) in enumerate(triangles):
        for u, v in ((a, b), (b, c), (c, a)):
            edges.setdefault((min(u, v), max(u, v)), []).append(f)
            directed[(u, v)] = directed.get((u, v), 0) + 1
    boundary = sum(1 for fs in edges.values() if len(fs) == 1)
    non_manifold = sum(1 for fs in edges.values() if len(fs) > 2)
    flipped = sum(1 for (u, v), fs in edges.items()
                  if len(fs) == 2
                  and (directed.get((u, v), 0) == 2 or directed.get((v, u), 0) == 2))
    duplicates = len(triangles) - len({tuple(sorted(t)) for t in triangles})
    degenerate = sum(1 for t in triangles if len(set(t)) < 3)
    parent = list(range(len(vertices)))

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for a, b, c in triangles:
        parent[find(a)] = find(b)
        parent[find(b)] = find(c)
    used = {v for t in triangles for v in t}
    components = len({find(v) for v in used})
    # non-manifold vertices: the triangles around the vertex form several fans
    around = {}
    for f, t in enumerate(triangles):
        for v in t:
            around.setdefault(v, []).append(f)
    nm_vertices = 0
    for v, fs in around.items():
        fan = {f: f for f in fs}

        def root(f):
            while fan[f] != f:
                f = fan[f]
            return f

        for f in fs:
            for w in triangles[f]:
                if w == v:
                    continue
                for g in edges[(min(v, w), max(v, w))]:
                    fan[root(f)] = root(g)
        if len({root(f) for f in fs}) > 1:
            nm_vertices += 1
    return {'vertices': len(vertices), 'triangles': len(triangles), 'components': components,
            'boundary_edges': boundary, 'non_manifold_edges': non_manifold,
            'non_manifold_vertices': nm_vertices, 'duplicate_triangles': duplicates,
            'degenerate_triangles': degenerate, 'inconsistent_edges': flipped,
            'isolated_vertices': len(vertices) - len(used),
            'euler': len(vertices) - len(edges) + len(triangles)}


def adjacency(vertices, triangles):
    adj = [dict() for _ in vertices]
    for a, b, c in triangles:
        for u, v in ((a, b), (b, c), (c, a)):
            if v not in adj[u]:
                d = norm(sub(vertices[u], vertices[v]))
                adj[u][v] = d
                adj[v][u] = d
    return [list(n.items()) for n in adj]


def dijkstra(adj, source):
    """Edge-graph geodesic distance from `source` to every vertex (an overestimate of the true
    surface distance, by a few percent on these irregular meshes)."""
    dist = [math.inf] * len(adj)
    dist[source] = 0.0
    heap = [(0.0, source)]
    while heap:
        d, u = heapq.heappop(heap)
        if d > dist[u]:
            continue
        for v, w in adj[u]:
            nd = d + w
            if nd < dist[v]:
                dist[v] = nd
                heapq.heappush(heap, (nd, v))
    return dist


def inside_votes(vertices, triangles, p):
    """How many of three rays from p cross the surface an odd number of times (3 = inside)."""
    votes = 0
    for axis in range(3):
        o1, o2 = (axis + 1) % 3, (axis + 2) % 3
        hits = 0
        for a, b, c in triangles:
            A, B, C = vertices[a], vertices[b], vertices[c]
            # ray p + t e_axis, t > 0: 2D point-in-triangle test in the (o1, o2) plane
            x, y = p[o1], p[o2]
            if (x < min(A[o1], B[o1], C[o1]) or x > max(A[o1], B[o1], C[o1])
                    or y < min(A[o2], B[o2], C[o2]) or y > max(A[o2], B[o2], C[o2])):
                continue
            d1 = (B[o1] - A[o1]) * (y - A[o2]) - (B[o2] - A[o2]) * (x - A[o1])
            d2 = (C[o1] - B[o1]) * (y - B[o2]) - (C[o2] - B[o2]) * (x - B[o1])
            d3 = (A[o1] - C[o1]) * (y - C[o2]) - (A[o2] - C[o2]) * (x - C[o1])
            if not ((d1 >= 0 and d2 >= 0 and d3 >= 0) or (d1 <= 0 and d2 <= 0 and d3 <= 0)):
                continue
            area = d1 + d2 + d3
            if area == 0:
                continue
            depth = (d2 * A[axis] + d3 * B[axis] + d1 * C[axis]) / area
            if depth > p[axis]:
                hits += 1
        votes += hits % 2
    return votes


def bbox_diagonal(vertices):
    lo = [min(v[i] for v in vertices) for i in range(3)]
    hi = [max(v[i] for v in vertices) for i in range(3)]
    return math.sqrt(sum((hi[i] - lo[i]) ** 2 for i in range(3)))


def summary(values):
    m = sum(values) / len(values)
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / len(values))
    return m, sd, min(values), max(values)


GEODESIC_PAIRS = [('head_top', 'left_hand'), ('head_top', 'right_hand'),
                  ('head_top', 'left_foot'), ('head_top', 'right_foot'),
                  ('left_hand', 'right_hand'), ('left_foot', 'right_foot'),
                  ('left_hand', 'left_foot'), ('right_hand', 'right_foot')]


def reference_rings(set_name, vertices, corres):
    """Per junction ring, on the reference mesh in its stated frame: the front and back arcs
    (members ahead of / behind the ring centre), the lateral ends (left, right) and each member's
    side (+1 left, -1 right)."""
    spec = SETS[set_name]
    up, forward = spec['up'], spec['forward']
    left = cross(up, forward)
    out = {}
    for junction in ('neck_junction', 'pelvis_junction'):
        ids = spec['landmarks'][junction]
        centre = mean([vertices[corres[t]] for t in ids])
        f = {t: dot(sub(vertices[corres[t]], centre), forward) for t in ids}
        lat = {t: dot(sub(vertices[corres[t]], centre), left) for t in ids}
        out[junction] = {'front': [t for t in ids if f[t] > 0],
                         'back': [t for t in ids if f[t] < 0],
                         'left_end': max(ids, key=lambda t: lat[t]),
                         'right_end': min(ids, key=lambda t: lat[t]),
                         'sides': {t: (1 if lat[t] > 0 else -1) for t in ids if abs(lat[t]) > 0.02}}
    return out


def mesh_stats(set_name, vertices, triangles, corres, ref_rings):
    spec = SETS[set_name]
    pts = landmark_points(set_name, vertices, corres)
    adj = adjacency(vertices, triangles)
    term_vertex = {n: corres[spec['landmarks'][n][0]] for n in TERMINALS}
    dist = {n: dijkstra(adj, v) for n, v in term_vertex.items()}
    out = {'check': mesh_check(vertices, triangles), 'diag': bbox_diagonal(vertices)}
    out['geodesic'] = {f'{a}-{b}': dist[a][term_vertex[b]] for a, b in GEODESIC_PAIRS}
    # extremity check: within 15 cm (geodesic) of the landmark, the vertex farthest (geodesic)
    # from the belly; its Euclidean distance to the landmark
    belly = dijkstra(adj, corres[spec['belly']])
    ext = {}
    for n in TERMINALS:
        near = [v for v, d in enumerate(dist[n]) if d < 0.15]
        far = max(near, key=lambda v: (belly[v], -v))
        ext[n] = norm(sub(vertices[far], vertices[term_vertex[n]]))
    out['extremity_offset'] = ext
    # junctions: inside (ray parity), depth (distance to the nearest vertex)
    for j in ('neck_junction', 'pelvis_junction'):
        p = pts[j][1]
        out[j] = {'inside_votes': inside_votes(vertices, triangles, p),
                  'depth': min(norm(sub(v, p)) for v in vertices)}
    out['torso'] = norm(sub(pts['neck_junction'][1], pts['pelvis_junction'][1]))
    # sides, in two steps that hold in any pose (a hand may cross the body's mid-plane):
    # 1. the limb roots (left/right shoulder, hip: the lateral ends of the junction rings on the
    #    reference mesh) lie on their side of the ring: signed distance along left = up x forward
    #    (up = pelvis -> neck junction, forward = front arc minus back arc of the ring) from the
    #    junction; and every ring vertex keeps the side it has on the reference mesh;
    # 2. each hand / foot is geodesically nearer to its own root than to the other one
    #    (ratio own / other < 1).
    up = unit(sub(pts['neck_junction'][1], pts['pelvis_junction'][1]))
    side = {}
    for junction, limb in (('neck_junction', 'hand'), ('pelvis_junction', 'foot')):
        info = ref_rings[junction]
        arc = sub(mean([vertices[corres[t]] for t in info['front']]),
                  mean([vertices[corres[t]] for t in info['back']]))
        forward = unit(sub(arc, tuple(dot(arc, up) * u for u in up)))
        left = cross(up, forward)
        centre = pts[junction][1]
        lv, rv = corres[info['left_end']], corres[info['right_end']]
        side['left_' + junction] = dot(sub(vertices[lv], centre), left)
        side['right_' + junction] = dot(sub(vertices[rv], centre), left)
        side['kept_' + junction] = sum(
            1 for t, sign in info['sides'].items()
            if dot(sub(vertices[corres[t]], centre), left) * sign > 0) / len(info['sides'])
        side['left_' + limb] = dist['left_' + limb][lv] / dist['left_' + limb][rv]
        side['right_' + limb] = dist['right_' + limb][rv] / dist['right_' + limb][lv]
        # per landmark, a length that should not depend on the pose: geodesic distance from the
        # terminal to its limb root (the head: mean over both shoulders); ring mean radius
        length = out.setdefault('limb_length', {})
        length['left_' + limb] = dist['left_' + limb][lv]
        length['right_' + limb] = dist['right_' + limb][rv]
        if junction == 'neck_junction':
            length['head_top'] = (dist['head_top'][lv] + dist['head_top'][rv]) / 2
        ring = [vertices[corres[t]] for t in spec['landmarks'][junction]]
        length[junction] = sum(norm(sub(q, centre)) for q in ring) / len(ring)
    out['side'] = side
    return out


def print_stats(set_name, stats):
    spec = SETS[set_name]
    stems = spec['stems']
    print(f"\n## {spec['title']} ({len(stems)} meshes)\n")
    keys = ['vertices', 'triangles', 'components', 'boundary_edges', 'non_manifold_edges',
            'non_manifold_vertices', 'duplicate_triangles', 'degenerate_triangles',
            'inconsistent_edges', 'isolated_vertices', 'euler']
    print('| mesh | ' + ' | '.join(keys) + ' | bbox diagonal |')
    print('|' + '---|' * (len(keys) + 2))
    for s in stems:
        c = stats[s]['check']
        print(f'| {s} | ' + ' | '.join(str(c[k]) for k in keys) + f" | {stats[s]['diag']:.3f} |")
    clean = [s for s in stems
             if all(stats[s]['check'][k] == 0 for k in
                    ('boundary_edges', 'non_manifold_edges', 'non_manifold_vertices',
                     'duplicate_triangles', 'degenerate_triangles', 'inconsistent_edges'))
             and stats[s]['check']['components'] == 1]
    print(f'\nclosed 2-manifold, one component, no duplicate triangles: {len(clean)} of '
          f'{len(stems)} ({", ".join(clean) or "none"})')
    tau = [0.1 * stats[s]['diag'] for s in stems]
    print(f'tau * bbox diagonal (tau = 0.1): {min(tau):.3f} .. {max(tau):.3f}')

    print('\nEdge-graph geodesic distances between terminals (pose-invariant up to the graph '
          'error): mean, standard deviation (CV), min..max')
    for group, members in spec['subjects'].items():
        print(f'\n| {group} | mean | sd | cv % | min | max |\n|---|---|---|---|---|---|')
        for a, b in GEODESIC_PAIRS:
            m, sd, lo, hi = summary([stats[s]['geodesic'][f'{a}-{b}'] for s in members])
            print(f'| {a} - {b} | {m:.3f} | {sd:.3f} | {100 * sd / m:.1f} | {lo:.3f} | {hi:.3f} |')

    print('\nPer landmark, a pose-invariant length: terminals: edge-graph geodesic distance to '
          'the limb root (hands: own shoulder, feet: own hip, head_top: mean of both shoulders; '
          'roots as in the side check below); junctions: mean distance of the ring vertices to '
          'the junction')
    for group, members in spec['subjects'].items():
        print(f'\n| {group} | mean | sd | cv % | min | max |\n|---|---|---|---|---|---|')
        for n in NAMES:
            m, sd, lo, hi = summary([stats[s]['limb_length'][n] for s in members])
            print(f'| {n} | {m:.3f} | {sd:.3f} | {100 * sd / m:.1f} | {lo:.3f} | {hi:.3f} |')

    print('\nTerminal vs the local geodesic extremity (farthest vertex from the belly within 15 cm '
          'of the landmark): Euclidean offset, mean / max over meshes, and max / (tau * diag)')
    print('\n| landmark | mean | max | max / (tau diag) |\n|---|---|---|---|')
    for n in TERMINALS:
        vals = [stats[s]['extremity_offset'][n] for s in stems]
        rel = max(stats[s]['extremity_offset'][n] / (0.1 * stats[s]['diag']) for s in stems)
        print(f'| {n} | {sum(vals) / len(vals):.3f} | {max(vals):.3f} | {rel:.2f} |')

    print('\nJunctions: inside on how many meshes (3 of 3 rays agree), depth = distance to the '
          'nearest mesh vertex (min .. max)')
    print('\n| junction | inside | depth min | depth max |\n|---|---|---|---|')
    for j in ('neck_junction', 'pelvis_junction'):
        inside = sum(1 for s in stems if stats[s][j]['inside_votes'] == 3)
        d = [stats[s][j]['depth'] for s in stems]
        print(f'| {j} | {inside}/{len(stems)} | {min(d):.3f} | {max(d):.3f} |')
    for group, members in spec['subjects'].items():
        m, sd, lo, hi = summary([stats[s]['torso'] for s in members])
        print(f'\nneck_junction - pelvis_junction ({group}): mean {m:.3f}, sd {sd:.3f} '
              f'(cv {100 * sd / m:.1f} %), {lo:.3f} .. {hi:.3f}')

    print('\nSides. Limb roots = lateral ends of the junction rings on the reference mesh '
          f"({spec['reference']}): signed distance from the junction along left = up x forward "
          '(up: pelvis -> neck junction, forward: front arc - back arc of the ring; left > 0, '
          'right < 0); ring vertices (more than 2 cm off the centre on the reference) that keep '
          'their side; hands and feet: edge-graph geodesic distance to the own root / to the '
          'other root (< 1 on the right limb)')
    print('\n| item | correct | min | max |\n|---|---|---|---|')
    for junction, what in (('neck_junction', 'shoulder'), ('pelvis_junction', 'hip')):
        for lr in ('left', 'right'):
            key = f'{lr}_{junction}'
            vals = [stats[s]['side'][key] for s in stems]
            sign = 1 if lr == 'left' else -1
            bad = [s for s in stems if sign * stats[s]['side'][key] <= 0]
            print(f'| {lr}_{what} (side) | {len(stems) - len(bad)}/{len(stems)}'
                  + (f' (not: {", ".join(bad)})' if bad else '')
                  + f' | {min(vals):.3f} | {max(vals):.3f} |')
        vals = [stats[s]['side']['kept_' + junction] for s in stems]
        full = sum(1 for v in vals if v == 1)
        print(f'| {junction} ring vertices on their side (share) | {full}/{len(stems)} all | '
              f'{min(vals):.2f} | {max(vals):.2f} |')
    for n in ('left_hand', 'right_hand', 'left_foot', 'right_foot'):
        vals = [stats[s]['side'][n] for s in stems]
        bad = [s for s in stems if stats[s]['side'][n] >= 1]
        print(f'| {n} (own / other root) | {len(stems) - len(bad)}/{len(stems)}'
              + (f' (not: {", ".join(bad)})' if bad else '')
              + f' | {min(vals):.2f} | {max(vals):.2f} |')


# ---------------------------------------------------------------------------------------------


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--data', default=DEFAULT_DATA,
                        help='folder with faust_a/ and scape_a/ (default: %(default)s)')
    parser.add_argument('--out', default=DEFAULT_OUT,
                        help='where <stem>.landmarks.json go (default: %(default)s)')
    parser.add_argument('--sets', nargs='+', choices=sorted(SETS), default=sorted(SETS))
    parser.add_argument('--check', action='store_true',
                        help='read and validate all inputs, write nothing')
    parser.add_argument('--stats', action='store_true',
                        help='print mesh checks and sanity figures (markdown) on stdout')
    args = parser.parse_args(argv)
    check_ids()
    if not os.path.isdir(args.data):
        print(f'error: data folder not found: {args.data}', file=sys.stderr)
        return 2
    outputs = {}
    stats = {}
    try:
        for set_name in args.sets:
            spec = SETS[set_name]
            stats[set_name] = {}
            ref_rings = None
            if args.stats:
                vertices, _, corres = load(args.data, set_name, spec['reference'])
                ref_rings = reference_rings(set_name, vertices, corres)
            for stem in spec['stems']:
                vertices, triangles, corres = load(args.data, set_name, stem)
                outputs[stem] = landmarks_json(set_name, stem,
                                               landmark_points(set_name, vertices, corres))
                if args.stats:
                    stats[set_name][stem] = mesh_stats(set_name, vertices, triangles, corres,
                                                       ref_rings)
    except DataError as error:
        print(f'error: {error}', file=sys.stderr)
        return 1
    if not args.check:
        os.makedirs(args.out, exist_ok=True)
        for stem, text in outputs.items():
            with open(os.path.join(args.out, stem + '.landmarks.json'), 'w', encoding='utf-8',
                      newline='\n') as stream:
                stream.write(text)
        print(f'wrote {len(outputs)} landmark files to {args.out}', file=sys.stderr)
    else:
        print(f'checked {len(outputs)} meshes: all inputs valid', file=sys.stderr)
    if args.stats:
        for set_name in args.sets:
            print_stats(set_name, stats[set_name])
    return 0


if __name__ == '__main__':
    sys.exit(main())
