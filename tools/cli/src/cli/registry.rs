//! Which compiled kernels this parakin has: the [`Registry`] the commands that need them
//! are generic over, and the reference mechanisms' ([`Builtin`]). Below the commands.

/// The compiled mechanisms a command can run on: the reference mechanisms of
/// `parakin-generated`, and in a parakin of a crate of one's own ([`super::run_with`]) its specs
/// too. Any other spec is specialised at run time ([`crate::jit`]).
pub trait Registry {
    /// Calls `visitor` with the compiled mechanism generated from the spec text whose
    /// FNV-1a 64 hash is `hash`; `None` if there is none.
    fn visit_spec<V: parakin_kernel::MechanismVisitor>(hash: u64, visitor: V) -> Option<V::Output>;
}

/// The reference mechanisms of `parakin-generated`.
pub struct Builtin;

impl Registry for Builtin {
    fn visit_spec<V: parakin_kernel::MechanismVisitor>(hash: u64, visitor: V) -> Option<V::Output> {
        parakin_generated::visit_spec(hash, visitor)
    }
}
