"""A tqdm bar over cases: done (resumed ones counted from the start), failures, time left."""

from __future__ import annotations

import sys


class Progress:
    def __init__(self, total: int, already_done: int, label: str, enabled: bool = True):
        self.failures = 0
        self.bar = None
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(total=total, initial=already_done, desc=label, unit="case", file=sys.stderr,
                            dynamic_ncols=True, smoothing=0.1)
            self.bar.set_postfix(failed=0)

    def update(self, failed: bool) -> None:
        self.failures += int(failed)
        if self.bar is not None:
            self.bar.set_postfix(failed=self.failures, refresh=False)
            self.bar.update(1)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
