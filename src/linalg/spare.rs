//! A workspace kept between the calls of a solver that is shared by reference: the
//! substitutions of a [`crate::linalg::factor::Factor`] and the free increments of a
//! [`crate::contact::condense::Condensation`] take theirs from a [`Spare`] and put it
//! back, so that a time step allocates none (docs/method.md section 4.7).

use std::sync::Mutex;

/// A buffer lent to one call at a time. A call that finds it lent (to another
/// thread) or empty makes its own; a clone starts empty.
#[derive(Debug)]
pub(crate) struct Spare<T>(Mutex<Option<T>>);

impl<T> Default for Spare<T> {
    fn default() -> Self {
        Self(Mutex::new(None))
    }
}

impl<T> Spare<T> {
    /// The kept buffer, if there is one and no other call holds it.
    pub fn take(&self) -> Option<T> {
        self.0.try_lock().ok().and_then(|mut kept| kept.take())
    }

    /// Keeps `buffer` for the next call (drops it if another call is putting one back).
    pub fn put(&self, buffer: T) {
        if let Ok(mut kept) = self.0.try_lock() {
            *kept = Some(buffer);
        }
    }
}

impl<T> Clone for Spare<T> {
    fn clone(&self) -> Self {
        Self::default()
    }
}
