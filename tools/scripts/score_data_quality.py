#!/usr/bin/env python3
"""Scores a fit's data-quality report against the known corruption of a synthetic capture.

    tools/scripts/score_data_quality.py SYNTH_DIR/synth.json FIT_DIR/report.json [...] [--min_outlier_m=0.05]
        [--markerset=CSV]

Swaps: a reported swap is right when it names the true pair and overlaps the true span (its
frames where either marker is visible); its start and end errors are in frames. Swaps that
overlap and share a marker compose (synth applies them in its list's order): over the overlap
three labels cycle, and exchanging any two of them is a step of undoing the cycle, so a
reported swap of two labels of one true cycle of three or more, somewhere in its span, is right
too (it counts for precision; recall still needs each true swap's pair). With --markerset,
recall and span error are also given for the swaps of markers that are not alone on their link
(a marker alone on its link, such as a hand's, is all that determines that link's own DOFs, and
a fit may bend them to follow the swapped label). "Labels restored" is the share of the visible
samples whose label holds another marker's sample that have their own label once the reported
swaps are undone in the report's order; "broken" counts the visible samples whose label was
right and is not after that. Outliers: a reported (marker, frame) is right when that sample
(the marker whose sample the label holds there) was displaced; recall counts the displaced
samples of at least --min_outlier_m that were still visible. Prints one table row per file
pair and, with several, the totals.
"""

import argparse
import json
import sys


def lone_markers(path):
    """Markers of a marker-set CSV (marker,link,...) that are the only one on their link."""
    links = {}
    with open(path) as f:
        for line in f:
            fields = [x.strip() for x in line.split(",")]
            if line.startswith("#") or len(fields) < 2 or fields[0] == "marker":
                continue
            links.setdefault(fields[1], []).append(fields[0])
    return {names[0] for names in links.values() if len(names) == 1}


def score(synth, report, min_outlier_m, lone):
    quality = report["data_quality"]
    found_swaps = [(frozenset(s["markers"]), s["start_frame"], s["end_frame"]) for s in quality["swaps"]]
    gaps = synth.get("gaps", {})

    def seen(marker, frame):
        if any(start <= frame < end for start, end in gaps.get(marker, [])):
            return False
        return not any(marker in d["markers"] and d["start"] <= frame < d["end"] for d in synth.get("dropouts", []))

    # Swaps of the same pair that overlap cancel: per pair, the frames swapped an odd number of
    # times; where both markers are occluded nothing is swapped, so a true span is that of its
    # swapped samples.
    frames = synth["frames"]
    parity = {}
    for s in synth["swaps"]:
        flips = parity.setdefault(frozenset(s["markers"]), [0] * frames)
        for f in range(s["start"], s["end"]):
            flips[f] ^= 1
    true_swaps = []
    for pair, flips in parity.items():
        a, b = sorted(pair)
        f = 0
        while f < frames:
            if not flips[f]:
                f += 1
                continue
            end = f
            while end < frames and flips[end]:
                end += 1
            swapped = [k for k in range(f, end) if seen(a, k) or seen(b, k)]
            if swapped:
                true_swaps.append((pair, swapped[0], swapped[-1] + 1))
            f = end
    # The true labelling: content[f][label] is the marker whose sample the label holds.
    names = synth["markers"]
    content = [{n: n for n in names} for _ in range(frames)]
    for s in synth["swaps"]:
        a, b = s["markers"]
        for f in range(s["start"], s["end"]):
            content[f][a], content[f][b] = content[f][b], content[f][a]

    def cycle_of(frame, label):
        members, m = {label}, content[frame][label]
        while m != label:
            members.add(m)
            m = content[frame][m]
        return members

    matched, span_errors = set(), []
    swap_tp = determined_tp = cycle_steps = 0
    for pair, start, end in found_swaps:
        hit = None
        for i, (tpair, tstart, tend) in enumerate(true_swaps):
            if i not in matched and tpair == pair and start < tend and tstart < end:
                hit = i
                break
        if hit is not None:
            matched.add(hit)
            swap_tp += 1
            if not pair & lone:
                determined_tp += 1
                span_errors.append(max(abs(start - true_swaps[hit][1]), abs(end - true_swaps[hit][2])))
        else:
            a, b = sorted(pair)
            if any(len(cycle_of(f, a)) >= 3 and b in cycle_of(f, a) for f in range(start, min(end, frames))):
                cycle_steps += 1
    # The labels once the report's swaps are undone, in its order.
    undone = [dict(c) for c in content]
    for s in quality["swaps"]:
        a, b = s["markers"]
        for f in range(s["start_frame"], min(s["end_frame"], frames)):
            undone[f][a], undone[f][b] = undone[f][b], undone[f][a]
    wrong = restored = broken = 0
    for f in range(frames):
        for label in names:
            if not seen(label, f):
                continue
            if content[f][label] != label:
                wrong += 1
                restored += undone[f][label] == label
            elif undone[f][label] != label:
                broken += 1
    truth = {}
    for o in synth["outliers"]:
        size = sum(c * c for c in o["offset_m"]) ** 0.5
        truth[(o["marker"], o["frame"])] = size
    # An outlier is displaced from the label's sample, which inside a swap is another marker's.
    truth = {(content[frame][label], frame): size for (label, frame), size in truth.items()}
    found = {(o["marker"], o["frame"]) for o in quality["outliers"]}
    outlier_tp = len(found & set(truth))
    big = {key for key, size in truth.items() if size >= min_outlier_m}
    return {
        "swaps_true": len(true_swaps), "swaps_found": len(found_swaps), "swaps_tp": swap_tp,
        "swaps_right": swap_tp + cycle_steps, "labels_wrong": wrong, "labels_restored": restored,
        "labels_broken": broken,
        "determined_true": sum(1 for pair, _, _ in true_swaps if not pair & lone), "determined_tp": determined_tp,
        "span_error_max": max(span_errors) if span_errors else 0,
        "outliers_true": len(big), "outliers_found": len(found), "outliers_tp": outlier_tp,
        "outliers_big_found": len(found & big),
    }


def ratio(a, b):
    return a / b if b else 1.0


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("pairs", nargs="+", help="synth.json report.json [synth.json report.json ...]")
    parser.add_argument("--min_outlier_m", type=float, default=0.05)
    parser.add_argument("--markerset", default=None, help="marker-set CSV: also score the swaps of markers not alone on their link")
    args = parser.parse_args()
    if len(args.pairs) % 2:
        sys.exit("score_data_quality.py: give synth.json and report.json in pairs")
    try:
        lone = lone_markers(args.markerset) if args.markerset else set()
    except OSError as e:
        sys.exit(f"score_data_quality.py: {e}")
    rows = []
    print("| clip | swap precision | swap recall | recall, not lone markers | span error (frames) | "
          "labels restored (broken) | outlier precision | outlier recall |")
    print("|---|---|---|---|---|---|---|---|")
    for i in range(0, len(args.pairs), 2):
        try:
            with open(args.pairs[i]) as f:
                synth = json.load(f)
            with open(args.pairs[i + 1]) as f:
                report = json.load(f)
        except (OSError, ValueError) as e:
            sys.exit(f"score_data_quality.py: {e}")
        r = score(synth, report, args.min_outlier_m, lone)
        rows.append(r)
        print(f"| {args.pairs[i + 1]} | {ratio(r['swaps_right'], r['swaps_found']):.3f} | "
              f"{ratio(r['swaps_tp'], r['swaps_true']):.3f} | {ratio(r['determined_tp'], r['determined_true']):.3f} | "
              f"{r['span_error_max']} | {ratio(r['labels_restored'], r['labels_wrong']):.3f} ({r['labels_broken']}) | "
              f"{ratio(r['outliers_tp'], r['outliers_found']):.3f} | "
              f"{ratio(r['outliers_big_found'], r['outliers_true']):.3f} |")
    if len(rows) > 1:
        t = {k: sum(r[k] for r in rows) for k in rows[0] if k != "span_error_max"}
        print(f"| all | {ratio(t['swaps_right'], t['swaps_found']):.3f} | {ratio(t['swaps_tp'], t['swaps_true']):.3f} | "
              f"{ratio(t['determined_tp'], t['determined_true']):.3f} | "
              f"{max(r['span_error_max'] for r in rows)} | "
              f"{ratio(t['labels_restored'], t['labels_wrong']):.3f} ({t['labels_broken']}) | "
              f"{ratio(t['outliers_tp'], t['outliers_found']):.3f} | "
              f"{ratio(t['outliers_big_found'], t['outliers_true']):.3f} |")


if __name__ == "__main__":
    main()
