"""Throwaway helpers for placing zoo landmarks: OFF loading, mesh stats, orthographic renders.

Run with /usr/bin/python3 (Debian python3-numpy, python3-matplotlib).
"""
import numpy as np


def load_off(path):
    """Return (V (n,3) float, F (m,3) int) from an OFF/COFF file; polygons are fan-triangulated."""
    tokens = []
    with open(path) as f:
        for line in f:
            line = line.split('#', 1)[0]
            tokens.extend(line.split())
    head = tokens[0]
    if not head.endswith('OFF'):
        raise ValueError(f'{path}: not an OFF file (header {head!r})')
    colored = head.startswith('C')
    nv, nf = int(tokens[1]), int(tokens[2])
    pos = 4
    per_vertex = 3 + (4 if colored else 0)
    # COFF vertex colours may be 3 or 4 values; detect from the token count.
    V = []
    if colored:
        # figure out the stride: the face block starts after nv vertex records.
        rest = len(tokens) - pos
        for stride in (7, 6, 3):
            try:
                first_face = pos + nv * stride
                k = int(tokens[first_face])
                if 3 <= k <= 10:
                    per_vertex = stride
                    break
            except (ValueError, IndexError):
                continue
    for i in range(nv):
        rec = tokens[pos:pos + per_vertex]
        V.append([float(x) for x in rec[:3]])
        pos += per_vertex
    F = []
    for i in range(nf):
        k = int(tokens[pos])
        idx = [int(x) for x in tokens[pos + 1:pos + 1 + k]]
        pos += 1 + k
        # skip face colours if present: they are floats/ints until next face; OFF allows them only
        # at the end of the line, which we lost. Assume none (true for the zoo meshes).
        for j in range(1, k - 1):
            F.append([idx[0], idx[j], idx[j + 1]])
    return np.array(V, float), np.array(F, int)


def components(nv, F):
    parent = np.arange(nv)

    def find(a):
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a
    for a, b, c in F:
        for x, y in ((a, b), (b, c)):
            rx, ry = find(x), find(y)
            if rx != ry:
                parent[rx] = ry
    roots = np.array([find(i) for i in range(nv)])
    return roots


def stats(V, F):
    e = np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1)
    _, counts = np.unique(e, axis=0, return_counts=True)
    used = np.zeros(len(V), bool)
    used[F.ravel()] = True
    roots = components(len(V), F)
    comp_sizes = np.unique(roots[used], return_counts=True)[1]
    return dict(nv=len(V), nf=len(F), boundary_edges=int((counts == 1).sum()),
                nonmanifold_edges=int((counts > 2).sum()), isolated_vertices=int((~used).sum()),
                components=sorted(comp_sizes.tolist(), reverse=True),
                bbox_min=V.min(0).round(4).tolist(), bbox_max=V.max(0).round(4).tolist(),
                diag=float(np.linalg.norm(V.max(0) - V.min(0))))


def view_matrix(azim_deg, elev_deg):
    """Rotation whose rows are (screen right, screen up, toward viewer) for a camera on a sphere
    around the y-up world: azimuth about +y from +z, elevation above the xz plane."""
    a, e = np.radians(azim_deg), np.radians(elev_deg)
    toward = np.array([np.cos(e) * np.sin(a), np.sin(e), np.cos(e) * np.cos(a)])
    right = np.cross([0.0, 1.0, 0.0], toward)
    if np.linalg.norm(right) < 1e-9:
        right = np.array([1.0, 0.0, 0.0])
    right /= np.linalg.norm(right)
    up = np.cross(toward, right)
    return np.stack([right, up, toward])


def render(ax, V, F, R, title='', up_axis=None):
    """Shaded orthographic render with painter's ordering; R rows = (right, up, toward viewer)."""
    from matplotlib.collections import PolyCollection
    Q = V @ R.T
    T = Q[F]
    n = np.cross(T[:, 1] - T[:, 0], T[:, 2] - T[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True) + 1e-30
    d = T[:, :, 2].mean(1)
    order = np.argsort(d)  # far first
    light = np.array([0.3, 0.5, 0.8]); light /= np.linalg.norm(light)
    shade = 0.25 + 0.7 * np.abs(n @ light)
    cols = np.clip(np.stack([shade * 0.85, shade * 0.85, shade * 0.95], 1), 0, 1)
    pc = PolyCollection(Q[F[order]][:, :, :2], facecolors=cols[order], edgecolors='none')
    ax.add_collection(pc)
    pad = 0.03 * (Q[:, :2].max(0) - Q[:, :2].min(0)).max()
    ax.set_xlim(Q[:, 0].min() - pad, Q[:, 0].max() + pad)
    ax.set_ylim(Q[:, 1].min() - pad, Q[:, 1].max() + pad)
    ax.set_aspect('equal')
    ax.set_title(title, fontsize=8)
    ax.tick_params(labelsize=6)
    return Q


def project(R, P):
    return np.asarray(P) @ R.T


def edges_of(F):
    e = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    e = np.unique(np.sort(e, axis=1), axis=0)
    return e


def geodesic_from(V, F, source):
    """Dijkstra over mesh edges from vertex `source` (approximate geodesic distance)."""
    import heapq
    e = edges_of(F)
    w = np.linalg.norm(V[e[:, 0]] - V[e[:, 1]], axis=1)
    adj = [[] for _ in range(len(V))]
    for (a, b), l in zip(e.tolist(), w.tolist()):
        adj[a].append((b, l))
        adj[b].append((a, l))
    dist = np.full(len(V), np.inf)
    dist[source] = 0.0
    heap = [(0.0, source)]
    while heap:
        d, v = heapq.heappop(heap)
        if d > dist[v]:
            continue
        for u, l in adj[v]:
            nd = d + l
            if nd < dist[u]:
                dist[u] = nd
                heapq.heappush(heap, (nd, u))
    return dist


def local_maxima(F, values, rings):
    """Vertices whose value is the maximum over their `rings`-ring neighbourhood."""
    e = edges_of(F)
    m = values.copy()
    for _ in range(rings):
        n = m.copy()
        np.maximum.at(n, e[:, 0], m[e[:, 1]])
        np.maximum.at(n, e[:, 1], m[e[:, 0]])
        m = n
    return np.nonzero(values >= m)[0]


def inside(V, F, p):
    """Ray-parity point-in-mesh test (rays along 3 skewed directions, majority vote)."""
    T = V[F]
    votes = 0
    for d in (np.array([1.0, 0.013, 0.021]), np.array([-0.017, 1.0, 0.011]), np.array([0.019, -0.023, 1.0])):
        d = d / np.linalg.norm(d)
        e1 = T[:, 1] - T[:, 0]
        e2 = T[:, 2] - T[:, 0]
        h = np.cross(d, e2)
        a = np.einsum('ij,ij->i', e1, h)
        ok = np.abs(a) > 1e-15
        f = np.where(ok, 1.0 / np.where(ok, a, 1), 0)
        s = p - T[:, 0]
        u = f * np.einsum('ij,ij->i', s, h)
        q = np.cross(s, e1)
        v = f * (q @ d)
        t = f * np.einsum('ij,ij->i', e2, q)
        hit = ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > 0)
        votes += int(hit.sum()) % 2
    return votes >= 2
