//! Online learning off the decision path: knowledge.updateRelations of each
//! processed scene runs on a worker thread that owns a handle to the same
//! store (oxigraph's store is shared and thread-safe), so a SPARQL UPDATE of
//! a busy scene (milliseconds) never delays the next action. Scenes are
//! applied in order; [`Learner::flush`] waits until every scene sent so far
//! is in the store, and reports the first error.
//!
//! Scenes that queue up while an update runs are written together in one
//! update (counters are sums, so the result is the same), so a learner that
//! falls behind catches up instead of falling further behind. On Linux the
//! worker runs in the idle scheduling class: on a one-core computer a
//! decision preempts it.

use geosem_knowledge::{Knowledge, KnowledgeError};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::thread::JoinHandle;

enum Job {
    Scene(Vec<(String, f32)>, Option<String>),
    Flush(Sender<Option<KnowledgeError>>),
}

/// The worker and its queue.
pub(crate) struct Learner {
    tx: Option<Sender<Job>>,
    worker: Option<JoinHandle<()>>,
}

impl Learner {
    /// Start a worker writing into `knowledge`'s store.
    pub(crate) fn start(mut knowledge: Knowledge) -> Learner {
        let (tx, rx): (Sender<Job>, Receiver<Job>) = channel();
        let worker = std::thread::Builder::new()
            .name("geosem-learner".into())
            .spawn(move || {
                lower_priority();
                let mut first_error: Option<KnowledgeError> = None;
                let mut pending: Option<Job> = None;
                while let Some(job) = pending.take().or_else(|| rx.recv().ok()) {
                    match job {
                        Job::Scene(objects, zone) => {
                            let mut batch = vec![(objects, zone)];
                            // Whatever queued meanwhile, up to the next flush.
                            while let Ok(next) = rx.try_recv() {
                                match next {
                                    Job::Scene(o, z) => batch.push((o, z)),
                                    flush => {
                                        pending = Some(flush);
                                        break;
                                    }
                                }
                            }
                            if let Err(e) = knowledge.update_relations_batch(&batch) {
                                first_error.get_or_insert(e);
                            }
                        }
                        Job::Flush(reply) => {
                            let _ = reply.send(first_error.take());
                        }
                    }
                }
            })
            .ok();
        Learner {
            tx: worker.as_ref().map(|_| tx),
            worker,
        }
    }

    /// Queue one scene's evidence.
    pub(crate) fn scene(&self, objects: Vec<(String, f32)>, zone: Option<String>) {
        if let Some(tx) = &self.tx {
            let _ = tx.send(Job::Scene(objects, zone));
        }
    }

    /// Wait until every queued scene is in the store.
    pub(crate) fn flush(&self) -> Result<(), KnowledgeError> {
        let Some(tx) = &self.tx else {
            return Err(KnowledgeError::LearnerNotStarted);
        };
        let (reply_tx, reply_rx) = channel();
        if tx.send(Job::Flush(reply_tx)).is_err() {
            return Err(KnowledgeError::LearnerStopped);
        }
        match reply_rx.recv() {
            Ok(None) => Ok(()),
            Ok(Some(e)) => Err(KnowledgeError::Learning(Box::new(e))),
            Err(_) => Err(KnowledgeError::LearnerStopped),
        }
    }
}

/// Put the calling thread in the idle scheduling class (Linux: per thread):
/// it runs only when no ordinary thread wants the core, so a decision never
/// waits for learning even on a one-core computer. Falls back to nice 19.
#[allow(unsafe_code)] // the one system call std has no wrapper for
fn lower_priority() {
    #[cfg(target_os = "linux")]
    // SAFETY: plain system calls on the calling thread with a valid
    // parameter block; failure leaves the priority as it was, harmlessly.
    unsafe {
        let tid = libc::syscall(libc::SYS_gettid) as libc::pid_t;
        let param = libc::sched_param { sched_priority: 0 };
        if libc::sched_setscheduler(tid, libc::SCHED_IDLE, &param) != 0 {
            libc::setpriority(libc::PRIO_PROCESS, tid as libc::id_t, 19);
        }
    }
}

impl Drop for Learner {
    fn drop(&mut self) {
        // Closing the queue ends the worker once it has applied what is queued.
        self.tx = None;
        if let Some(w) = self.worker.take() {
            let _ = w.join();
        }
    }
}
