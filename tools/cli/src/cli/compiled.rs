//! Which compiled kernels a command runs on: those of this parakin's registry or the
//! reference mechanisms', found by the hash of the spec's text (any other spec is
//! specialised at run time: [`crate::jit`]).

use super::registry::Registry;
use parakin_kernel::{Mechanism, MechanismVisitor};

/// A registry holding the compiled kernels of `R` or of the reference mechanisms.
pub struct Either<R>(core::marker::PhantomData<R>);

impl<R: Registry> Either<R> {
    /// Calls `visitor` with the compiled mechanism of the spec text hashed `hash`, from `R`
    /// or else the reference mechanisms; `None` if neither has it.
    pub fn visit<V: MechanismVisitor>(hash: u64, visitor: V) -> Option<V::Output> {
        // `visit_spec` consumes the visitor; probe first with a visitor that does nothing.
        if R::visit_spec(hash, Probe).is_some() {
            R::visit_spec(hash, visitor)
        } else {
            parakin_generated::visit_spec(hash, visitor)
        }
    }
}

/// A visitor that only tells that a mechanism was found.
struct Probe;

impl MechanismVisitor for Probe {
    type Output = ();
    fn visit<
        M: Mechanism<N, A, P>,
        const N: usize,
        const A: usize,
        const P: usize,
        const R: usize,
    >(
        self,
    ) {
    }
}
