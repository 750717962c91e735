#!/usr/bin/env python3
"""Compare a URDF marker set with a real capture by marker-to-marker distances.

Computes every marker's position at q = 0 (floating base at identity, all joints at zero) from the
URDF (joint origins xyz/rpy composed down the tree; axes are not needed at q = 0) and the marker CSV
(`marker,link,x,y,z[,weight]`, metres, link frame, `#` comments), then compares distances between
markers with the same distances measured in a capture:

  * pairs on the same link are rigid in the model, so the capture median should match them up to
    subject size and skin motion;
  * pairs across one or more joints (given with --pairs, e.g. LFWT:LTHI) depend on the pose; they
    are printed for information and left out of the summary.

The capture is a C3D (Intel byte order, float or integer points, no DEC/MIPS) or an OpenSim TRC
(mm or m). Labels are matched after stripping a subject prefix such as "Male:". Samples at exactly
(0, 0, 0), NaN, or with a negative C3D residual are treated as missing.

Usage:
  tools/scripts/check_markerset.py --urdf configs/models/performer.urdf \
      --markers configs/markersets/performer_cmu41.csv --capture ../shared/data/c3d/cmu/85_02.c3d
Options: --pairs A:B,C:D (extra cross-joint pairs), --scale S (multiply model distances by S,
e.g. subject height / 1.75).

Python 3 + numpy only.
"""
import argparse
import math
import struct
import sys
import xml.etree.ElementTree as ET

import numpy as np


# ----------------------------------------------------------------------------- URDF at q = 0
def rpy_matrix(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    # URDF: R = Rz(yaw) * Ry(pitch) * Rx(roll)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def urdf_home_poses(path):
    """Returns ({link: 4x4 pose in the root frame at q = 0}, root link name)."""
    root = ET.parse(path).getroot()
    links = [l.get('name') for l in root.findall('link')]
    child_of = {}
    for j in root.findall('joint'):  # only direct children of <robot>: skips <transmission><joint>
        parent, child = j.find('parent').get('link'), j.find('child').get('link')
        o = j.find('origin')
        xyz = [float(v) for v in (o.get('xyz', '0 0 0') if o is not None else '0 0 0').split()]
        rpy = [float(v) for v in (o.get('rpy', '0 0 0') if o is not None else '0 0 0').split()]
        T = np.eye(4)
        T[:3, :3] = rpy_matrix(*rpy)
        T[:3, 3] = xyz
        child_of[child] = (parent, T)
    roots = [l for l in links if l not in child_of]
    if len(roots) != 1:
        sys.exit('%s: expected one root link, found %s' % (path, roots))
    poses = {roots[0]: np.eye(4)}

    def pose(link):
        if link not in poses:
            parent, T = child_of[link]
            poses[link] = pose(parent) @ T
        return poses[link]

    for l in links:
        pose(l)
    return poses, roots[0]


def read_markerset(path):
    markers = []
    for lineno, line in enumerate(open(path), 1):
        s = line.strip()
        if not s or s.startswith('#'):
            continue
        f = [x.strip() for x in s.split(',')]
        if f[0] == 'marker':
            continue
        markers.append((f[0], f[1], np.array([float(v) for v in f[2:5]]), lineno))
    return markers


# ----------------------------------------------------------------------------- captures
def read_c3d(path):
    """Minimal Intel-order C3D point reader. Returns (labels, xyz[frames, points, 3] in m, valid mask)."""
    b = open(path, 'rb').read()
    header = struct.unpack('<256h', b[:512])
    param_block = b[0]
    p0 = (param_block - 1) * 512
    if b[p0 + 3] != 84:
        sys.exit('%s: only Intel (processor type 84) C3D files are supported' % path)
    nblocks = b[p0 + 2]
    groups, params = {}, {}
    i, end = p0 + 4, p0 + nblocks * 512
    while i < end:
        nlen, gid = struct.unpack('bb', b[i:i + 2])
        if nlen == 0:
            break
        name = b[i + 2:i + 2 + abs(nlen)].decode('latin1').upper()
        j = i + 2 + abs(nlen)
        offset = struct.unpack('<h', b[j:j + 2])[0]
        if gid < 0:
            groups[-gid] = name
        else:
            k = j + 2
            typ, ndim = struct.unpack('bB', b[k:k + 2])
            dims = list(b[k + 2:k + 2 + ndim])
            k += 2 + ndim
            n = int(np.prod(dims)) if dims else 1
            raw = b[k:k + n * abs(typ)]
            if typ == -1:
                val = raw.decode('latin1')
                if len(dims) == 2:
                    val = [val[q * dims[0]:(q + 1) * dims[0]].strip() for q in range(dims[1])]
            elif typ == 1:
                val = list(raw)
            elif typ == 2:
                val = list(struct.unpack('<%dh' % n, raw))
            else:
                val = list(struct.unpack('<%df' % n, raw))
            params[(gid, name)] = val
        if offset == 0:
            break
        i = j + offset
    P = {groups.get(g, '?') + ':' + n: v for (g, n), v in params.items()}
    npoints = P['POINT:USED'][0]
    scale = P['POINT:SCALE'][0]
    data_start = P['POINT:DATA_START'][0]
    units = P.get('POINT:UNITS', 'mm')
    units = (units[0] if isinstance(units, list) else units).strip().lower()
    nframes = header[4] - header[3] + 1
    nanalog = header[2]  # analog samples (all channels) stored after the points of each frame
    start = (data_start - 1) * 512
    if scale < 0:
        rec = np.dtype('<f4')
        per_frame = npoints * 4 + nanalog
        d = np.frombuffer(b[start:start + nframes * per_frame * 4], dtype=rec).reshape(nframes, per_frame)
        pts = d[:, :npoints * 4].reshape(nframes, npoints, 4).astype(float)
        xyz, resid = pts[:, :, :3], pts[:, :, 3]
    else:
        per_frame = npoints * 4 + nanalog
        d = np.frombuffer(b[start:start + nframes * per_frame * 2], dtype='<i2').reshape(nframes, per_frame)
        pts = d[:, :npoints * 4].reshape(nframes, npoints, 4).astype(float)
        xyz, resid = pts[:, :, :3] * scale, pts[:, :, 3]
    unit = 0.001 if units == 'mm' else 1.0
    valid = (resid >= 0) & np.any(xyz != 0, axis=2)
    labels = [l.split(':')[-1] for l in P['POINT:LABELS'][:npoints]]
    return labels, xyz * unit, valid


def read_trc(path):
    lines = open(path).read().split('\n')
    units = lines[2].split('\t')[4].strip().lower()
    names = [x.strip() for x in lines[3].split('\t')[2:] if x.strip()]
    rows = []
    for line in lines[5:]:
        f = line.rstrip('\r\n').split('\t')
        if len(f) < 3 or not f[0].strip():
            continue
        vals = [float(x) if x.strip() else np.nan for x in f[2:2 + 3 * len(names)]]
        vals += [np.nan] * (3 * len(names) - len(vals))
        rows.append(vals)
    xyz = np.array(rows).reshape(len(rows), len(names), 3) * (0.001 if units == 'mm' else 1.0)
    valid = ~np.any(np.isnan(xyz), axis=2) & np.any(np.nan_to_num(xyz) != 0, axis=2)
    return [n.split(':')[-1] for n in names], xyz, valid


# ----------------------------------------------------------------------------- main
def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--urdf', required=True)
    ap.add_argument('--markers', required=True)
    ap.add_argument('--capture', required=True)
    ap.add_argument('--pairs', default='')
    ap.add_argument('--scale', type=float, default=1.0)
    a = ap.parse_args()

    poses, root = urdf_home_poses(a.urdf)
    markers = read_markerset(a.markers)
    model = {}
    link_of = {}
    for name, link, p, lineno in markers:
        if link not in poses:
            sys.exit('%s:%d: unknown link "%s"' % (a.markers, lineno, link))
        model[name] = (poses[link] @ np.append(p, 1.0))[:3]
        link_of[name] = link
    if a.capture.lower().endswith('.c3d'):
        labels, xyz, valid = read_c3d(a.capture)
    else:
        labels, xyz, valid = read_trc(a.capture)
    index = {l: i for i, l in enumerate(labels)}
    absent = [m for m in model if m not in index]
    if absent:
        print('markers not in the capture: %s' % ' '.join(absent))
    dead = [m for m in model if m in index and not valid[:, index[m]].any()]
    if dead:
        print('markers missing in every frame: %s' % ' '.join(dead))
    usable = [m for m in model if m in index and m not in dead]

    def capture_distance(m1, m2):
        i, j = index[m1], index[m2]
        ok = valid[:, i] & valid[:, j]
        d = np.linalg.norm(xyz[ok, i] - xyz[ok, j], axis=1)
        return np.median(d), d.std(), ok.sum()

    rows = []
    for k, m1 in enumerate(usable):
        for m2 in usable[k + 1:]:
            if link_of[m1] == link_of[m2]:
                dm = a.scale * np.linalg.norm(model[m1] - model[m2])
                dc, sd, n = capture_distance(m1, m2)
                rows.append((link_of[m1], m1, m2, dm, dc, sd, n))
    print('%d markers, %d frames; model distances at q = 0 x %.3f; capture = median over frames' %
          (len(usable), xyz.shape[0], a.scale))
    print('\nsame-link pairs (rigid in the model):')
    print('%-12s %-15s %-15s %8s %8s %8s %7s' % ('link', 'marker', 'marker', 'model', 'capture', 'diff', 'cap.sd'))
    by_link = {}
    for link, m1, m2, dm, dc, sd, n in rows:
        by_link.setdefault(link, []).append(dc - dm)
        print('%-12s %-15s %-15s %8.3f %8.3f %+8.3f %7.4f' % (link, m1, m2, dm, dc, dc - dm, sd))
    if rows:
        diffs = np.array([r[4] - r[3] for r in rows])
        ratios = np.array([r[4] / r[3] for r in rows if r[3] > 0.05])
        print('\nper link: RMS of (capture - model) in mm')
        for link, dl in by_link.items():
            print('  %-12s %3d pairs  %6.1f' % (link, len(dl), 1000 * math.sqrt(np.mean(np.square(dl)))))
        print('all %d same-link pairs: RMS %.1f mm, mean %+.1f mm, max |diff| %.1f mm; median capture/model ratio '
              '(pairs > 5 cm) %.3f' % (len(rows), 1000 * math.sqrt(np.mean(diffs ** 2)), 1000 * diffs.mean(),
                                       1000 * np.abs(diffs).max(), np.median(ratios) if len(ratios) else float('nan')))
    if a.pairs:
        print('\ncross-joint pairs (pose dependent; model at q = 0):')
        for pair in a.pairs.split(','):
            m1, m2 = pair.split(':')
            if m1 not in usable or m2 not in usable:
                print('  %s: not available' % pair)
                continue
            dm = a.scale * np.linalg.norm(model[m1] - model[m2])
            dc, sd, n = capture_distance(m1, m2)
            print('  %-15s %-15s model %.3f capture %.3f (sd %.3f) diff %+.3f' % (m1, m2, dm, dc, sd, dc - dm))


if __name__ == '__main__':
    main()
