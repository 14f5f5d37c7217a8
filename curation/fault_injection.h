// Deterministic crash points for the kill-and-resume tests.
//
// `IKEER_FAULT=<point>:<n>` in the environment makes the process kill itself with SIGKILL the
// n-th time it reaches `point` — exactly what a power cut or `kill -9` at that instant would
// do, but reproducible. Points (in commit order):
//   sample_added       a kept sample was appended to the open (temporary) shard
//   shard_renamed      a shard was renamed into place, before its ledger commit
//   kept_committed     a shard's sequences were committed to the ledger
//   rejected_committed a dropped/failed sequence was committed to the ledger
// Unset (the normal case) costs one getenv at start-up.
#pragma once

namespace ikeer::curation {

void FaultPoint(const char* point);

}  // namespace ikeer::curation
