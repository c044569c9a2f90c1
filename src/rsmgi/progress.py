"""Progress bars for long CPU work (path-traced references), on stderr, only on a terminal."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager

from tqdm import tqdm


@contextmanager
def progress(total: int, desc: str, unit: str = "spp") -> Iterator[Callable[[int], object]]:
    """Yields `update(n, **shown)` (`shown`: counts to show beside the rate and ETA, such
    as failures); the bar is hidden when stderr is not a terminal (CI, pipes)."""
    with tqdm(total=total, desc=desc, unit=unit, disable=None, leave=False, file=sys.stderr) as bar:

        def update(n: int, **shown) -> None:
            if shown:
                bar.set_postfix(shown, refresh=False)
            bar.update(n)

        yield update
