"""``--shard K/N``: one of N parallel tasks of a batch, as the command line spells it and as
batch reports record it. One rule for both: K and N are integers (ASCII digits on the command
line, never booleans in a report) with 1 <= K <= N <= MAX_SHARDS."""
from __future__ import annotations

import os
import re
from dataclasses import dataclass

from .errors import UsageError
from .text import quote

MAX_SHARDS = 1_000_000  # tasks of one split: far above any farm's job array (Slurm's is 4M at most)

_SPELLING = re.compile(r"[ \t]*([0-9]+)[ \t]*/[ \t]*([0-9]+)[ \t]*")  # ASCII digits only

def shard_problem(index: object, count: object) -> str:
    """What is wrong with an index and a count ("" when nothing is)."""
    if type(index) is not int or type(count) is not int:  # bool is an int: refused too
        return "expected an integer index and count"
    if not 1 <= count <= MAX_SHARDS:
        return f"expected a count from 1 to {MAX_SHARDS:,}, got {count:,}"
    if not 1 <= index <= count:
        return f"expected an index from 1 to the count ({count:,}), got {index:,}"
    return ""


@dataclass(frozen=True)
class Shard:
    """The K-th of N parallel tasks (1-based, as job arrays number them). Jobs are dealt
    round-robin in the order of their output paths relative to the output folder, so a shard's
    share depends only on the scene list, never on the machine or the run."""
    index: int
    count: int

    def __post_init__(self):
        problem = shard_problem(self.index, self.count)
        if problem:
            raise UsageError(f"shard {self.index!r}/{self.count!r}: {problem}")

    @classmethod
    def parse(cls, text: str) -> "Shard":
        m = _SPELLING.fullmatch(text)
        usage = f"--shard {quote(text)}: expected K/N with 1 <= K <= N (ASCII digits), e.g. 3/8"
        if not m:
            raise UsageError(usage)
        k, n = (g.lstrip("0") or "0" for g in m.groups())
        if len(n) > len(str(MAX_SHARDS)) or int(n) > MAX_SHARDS:  # never int() of 10^6 digits
            raise UsageError(f"--shard {quote(text)}: at most {MAX_SHARDS:,} shards")
        if len(k) > len(n) or not 1 <= int(k) <= int(n):
            raise UsageError(usage)
        return cls(int(k), int(n))

    def select(self, jobs: list, out_dir: str) -> list:
        """This shard's jobs: every N-th, from the K-th, in the order of their outputs."""
        ordered = sorted(jobs, key=lambda j: os.path.relpath(j.output, out_dir))
        return ordered[self.index - 1::self.count]

    @property
    def record_name(self) -> str:
        return f".maxpath-batch.shard-{self.index}-of-{self.count}.json"

    def as_dict(self) -> dict:
        return {"index": self.index, "count": self.count}
