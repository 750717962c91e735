# How fits behave as a Python user runs them: progress, threads, many fits in one process.
import threading
import time

import numpy as np

import wavefit


def rss_bytes():
    with open("/proc/self/status") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) * 1024
    raise RuntimeError("no VmRSS in /proc/self/status")


def test_progress_gets_each_round(model, short_clip):
    rounds = []
    result = wavefit.fit(short_clip, model, progress=rounds.append)
    assert len(rounds) == len(result.rounds) >= 2
    assert [r["round"] for r in rounds] == list(range(len(rounds)))
    assert rounds == result.rounds
    assert rounds[-1]["marker_rms_m"] == result.rounds[-1]["marker_rms_m"]


def test_progress_counts_windows(model):
    markers = wavefit.read_markers(wavefit_clip(), end=2.0)
    rounds = []
    result = wavefit.fit(markers, model, progress=rounds.append, max_rounds=1, window_seconds=1.0,
                         window_overlap_seconds=0.25)
    assert result.num_windows == 3 and result.trajectory.kind == "blended"
    assert [r["window"] for r in rounds] == [0, 1, 2]
    assert len(result.coefficients) == 3
    assert len(result.report["windows"]) == 3
    assert [w["window"] for w in result.windows] == [0, 1, 2]
    assert result.windows[-1]["last_frame"] == 240


def wavefit_clip():
    from conftest import CLIP
    return CLIP


def test_another_thread_runs_during_a_fit(model):
    markers = wavefit.read_markers(wavefit_clip(), end=2.0)
    longest_wait = [0.0]
    stop = threading.Event()

    def spin():
        last = time.perf_counter()
        while not stop.is_set():
            now = time.perf_counter()
            longest_wait[0] = max(longest_wait[0], now - last)
            last = now

    spinner = threading.Thread(target=spin)
    spinner.start()
    try:
        time.sleep(0.02)
        longest_wait[0] = 0.0
        start = time.perf_counter()
        result = wavefit.fit(markers, model)
        seconds = time.perf_counter() - start
    finally:
        stop.set()
        spinner.join()
    # Were the GIL held through the fit, the other thread would wait for about the whole fit; it
    # only ever waits for Python's switch interval (5 ms) and the scheduler of a loaded machine.
    print("fit %.3f s, longest wait of the other thread %.3f s" % (seconds, longest_wait[0]))
    assert seconds > 0.1
    assert longest_wait[0] < 0.5 * seconds
    assert result.iterations > 0


def test_concurrent_fits_equal_sequential_ones(model, short_clip):
    expected = wavefit.fit(short_clip, model).trajectory.sample(short_clip.times)
    outputs = [None] * 3

    def work(i):
        outputs[i] = wavefit.fit(short_clip, model).trajectory.sample(short_clip.times)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(3)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    for output in outputs:
        assert np.array_equal(output, expected)


# Stated bound: after 20 warm-up fits (allocator pools, lazily loaded code), 200 more fits of the
# short clip grow the resident set by less than 4 MB (measured: 0.0 MB). Keeping every result costs
# 25 MB (125 kB each), so a leak of a sixth of one fit's data per fit would exceed the bound.
MEMORY_BOUND_BYTES = 4 * 1024 * 1024


def test_200_fits_do_not_grow_memory(model, short_clip):
    for _ in range(20):
        wavefit.fit(short_clip, model).report
    before = rss_bytes()
    for i in range(200):
        result = wavefit.fit(short_clip, model)
        if i % 20 == 0:
            result.report
        del result
    growth = rss_bytes() - before
    print("RSS growth over 200 fits: %.1f MB" % (growth / 2**20))
    assert growth < MEMORY_BOUND_BYTES
