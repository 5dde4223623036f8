// The memory budget every allocation guard checks against, and byte sizes
// as people write them.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace graspmap {

// Memory the machine can give this process now: MemAvailable, or the cgroup
// limit minus current usage where that is lower. 0 when unknown.
uint64_t available_memory_bytes();

// The memory budget every guard checks against: the one the caller set
// (set_memory_budget, once, before the target is prepared: a process-wide
// setting like the thread count), else what is available now. 0 when unknown.
uint64_t memory_budget_bytes();
// 0: back to the memory available. `set_by` names what set it in the
// caller's terms (a command-line flag, a keyword argument): refusals quote
// it so that the user knows what to change; empty: they name nothing.
void set_memory_budget(uint64_t bytes, const std::string& set_by = "");
bool memory_budget_is_set();
// The `set_by` of the budget in force; empty when none was set or named.
std::string memory_budget_set_by();

// Throws std::runtime_error naming the estimate when `bytes` would not fit
// the memory budget.
void require_memory(uint64_t bytes, const std::string& what);

std::string format_bytes(uint64_t bytes);
// "4G", "512M", "1.5GiB", "100000" -> bytes (K, M, G, T are powers of 1024;
// an optional "B" or "iB" may follow). Throws std::invalid_argument with one
// line for anything else; BytesOutOfRange (one too) for a well-formed size
// of zero or of more than 2^63 bytes, a value out of range rather than
// malformed (the command line's exit 1, not 2).
struct BytesOutOfRange : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};
uint64_t parse_bytes(const std::string& text);

}  // namespace graspmap
