// How much memory this process can have, so that an allocation that cannot
// fit (a 65537^2 film, a 20000^2 texture) fails before it starts, with the
// number, instead of a bad_alloc (or the OOM killer) later.
#pragma once
#include <cstddef>
#include <string>

namespace lsc {

// The smallest of: physical memory (MemTotal), the address-space and data
// limits (ulimit -v / -d) and the cgroup's memory.max. SIZE_MAX when none
// is known. Total, not available, memory: the answer must not depend on
// what other processes happen to hold.
size_t MemoryLimitBytes();
// What that limit is ("physical memory", "ulimit -v", "cgroup memory.max").
std::string MemoryLimitName();

// True when `bytes` more (beyond what the process holds now) fit under
// MemoryLimitBytes(). Otherwise false with *error = "<what> needs 64.0 GiB,
// more than the 23.4 GiB of physical memory".
bool CheckFitsInMemory(size_t bytes, const std::string &what, std::string *error);

// "12.0 MiB", "64.0 GiB".
std::string FormatBytes(size_t bytes);
// Resident set size of this process now (0 if unknown).
size_t CurrentRSSBytes();

}  // namespace lsc
