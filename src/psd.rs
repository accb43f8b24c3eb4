//! Size distributions (Fuller/Stroeven, sieve curves), mix design and sampling (formulation §1).
//!
//! (Placeholder: filled in by the issue that owns this layer.)
