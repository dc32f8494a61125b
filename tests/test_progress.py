"""Progress bars: tqdm on a terminal, a few plain lines in a log."""

import io
import os
import subprocess
import sys

from tqdm import tqdm

from lfo.core.progress import LOG_STEPS, LogProgress, progress_bar


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_a_terminal_gets_tqdm_and_a_file_plain_lines():
    assert type(progress_bar(total=1, file=Terminal())) is tqdm
    log = io.StringIO()
    bar = progress_bar(total=1000, file=log, unit="s")
    assert isinstance(bar, LogProgress)
    for k in range(1, 1001):
        bar.n = k
        bar.refresh()
    bar.close()
    lines = log.getvalue().splitlines()
    assert "\r" not in log.getvalue()
    # the start, each tenth, nothing more
    assert len(lines) == LOG_STEPS + 1
    assert lines[0].startswith("0%") and lines[-1].startswith("100%")
    assert [int(line.split("%")[0]) for line in lines] == list(range(0, 101, 100 // LOG_STEPS))


def test_close_writes_the_last_state_once():
    log = io.StringIO()
    with progress_bar(total=10, file=log, mininterval=0) as bar:
        for _ in range(7):
            bar.update()
    lines = log.getvalue().splitlines()
    assert lines[-1].startswith("70%") and sum(line.startswith("70%") for line in lines) == 1


def test_particles_command_writes_few_lines_to_a_pipe(tmp_path):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([os.getcwd(), os.environ.get("PYTHONPATH", "")]))
    done = subprocess.run([sys.executable, "-m", "lfo.app.cli", "particles", "--duration", "0.5", "--out",
                           str(tmp_path / "r.h5")], capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "\r" not in done.stderr
    assert 2 <= len(done.stderr.splitlines()) <= LOG_STEPS + 2
    assert done.stderr.splitlines()[-1].startswith("100%")
