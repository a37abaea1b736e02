// 64-bit FNV-1a (Fowler, Noll, Vo; offset basis 14695981039346656037 and
// prime 1099511628211 as in the IETF draft draft-eastlake-fnv): the
// fingerprints of surface-mesh cache keys and checkpoints. Catches changed
// or corrupted bytes; not a cryptographic hash.
#pragma once

#include <cstddef>
#include <cstdint>

namespace bbfem {

/// FNV-1a 64 of `size` bytes, continuing from `hash` (the offset basis by default).
inline std::uint64_t fnv1a64(const void* data, std::size_t size, std::uint64_t hash = 14695981039346656037ull) {
  // Per byte: xor it in, then multiply by the FNV prime.
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) {
    hash ^= p[i];
    hash *= 1099511628211ull;
  }
  return hash;
}

}  // namespace bbfem
