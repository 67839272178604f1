//! The events of enqueued commands, kept while profiling is on, so a caller
//! can read each command's device time once the queue has run it.

use std::cell::RefCell;

use ocl::builders::{BufferCmd, KernelCmd};
use ocl::{Event, OclPrm};

/// Events of the commands enqueued through [`EventLog::enqueue`] since
/// profiling was turned on (nothing is kept while it is off).
#[derive(Debug, Default)]
pub struct EventLog(RefCell<Option<Vec<Event>>>);

impl EventLog {
    /// Starts (or stops) keeping events; stopping drops those kept.
    pub fn set_profiling(&self, on: bool) {
        *self.0.borrow_mut() = on.then(Vec::new);
    }

    /// Enqueues a command with `enqueue`, which gets an event to record into
    /// while profiling is on.
    pub fn enqueue(&self, enqueue: impl FnOnce(Option<&mut Event>) -> ocl::Result<()>) -> ocl::Result<()> {
        match self.0.borrow_mut().as_mut() {
            Some(events) => {
                let mut event = Event::empty();
                enqueue(Some(&mut event))?;
                events.push(event);
                Ok(())
            }
            None => enqueue(None),
        }
    }

    /// Enqueues a kernel.
    ///
    /// # Safety
    /// As `KernelCmd::enq`: every argument is set, and the kernel touches no
    /// memory outside its buffers for the work size given.
    pub unsafe fn enqueue_kernel(&self, cmd: KernelCmd) -> ocl::Result<()> {
        // SAFETY: the caller's promise above.
        self.enqueue(|event| match event {
            Some(event) => unsafe { cmd.enew(event).enq() },
            None => unsafe { cmd.enq() },
        })
    }

    /// Enqueues a buffer command (a copy or fill).
    pub fn enqueue_buffer<T: OclPrm>(&self, cmd: BufferCmd<T>) -> ocl::Result<()> {
        self.enqueue(|event| match event {
            Some(event) => cmd.enew(event).enq(),
            None => cmd.enq(),
        })
    }

    /// The events kept so far (profiling stays on).
    pub fn take(&self) -> Vec<Event> {
        self.0.borrow_mut().as_mut().map(std::mem::take).unwrap_or_default()
    }
}
