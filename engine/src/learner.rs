//! Online learning off the decision path: knowledge.updateRelations of each
//! processed scene runs on a worker thread that owns a handle to the same
//! store (oxigraph's store is shared and thread-safe), so a SPARQL UPDATE of
//! a busy scene (milliseconds) never delays the next action. Scenes are
//! applied in order; [`Learner::flush`] waits until every scene sent so far
//! is in the store, and reports the first error.

use geosem_knowledge::{Knowledge, KnowledgeError};
use std::sync::mpsc::{channel, Receiver, Sender};
use std::thread::JoinHandle;

enum Job {
    Scene(Vec<(String, f32)>, Option<String>),
    Flush(Sender<Option<String>>),
}

/// The worker and its queue.
pub struct Learner {
    tx: Option<Sender<Job>>,
    worker: Option<JoinHandle<()>>,
}

impl Learner {
    /// Start a worker writing into `knowledge`'s store.
    pub fn start(mut knowledge: Knowledge) -> Learner {
        let (tx, rx): (Sender<Job>, Receiver<Job>) = channel();
        let worker = std::thread::Builder::new()
            .name("geosem-learner".into())
            .spawn(move || {
                let mut first_error: Option<String> = None;
                for job in rx {
                    match job {
                        Job::Scene(objects, zone) => {
                            if let Err(e) = knowledge.update_relations(&objects, zone.as_deref()) {
                                first_error.get_or_insert_with(|| e.to_string());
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
    pub fn scene(&self, objects: Vec<(String, f32)>, zone: Option<String>) {
        if let Some(tx) = &self.tx {
            let _ = tx.send(Job::Scene(objects, zone));
        }
    }

    /// Wait until every queued scene is in the store.
    pub fn flush(&self) -> Result<(), KnowledgeError> {
        let Some(tx) = &self.tx else {
            return Err(KnowledgeError::Store(
                "the learning worker could not be started".into(),
            ));
        };
        let (reply_tx, reply_rx) = channel();
        if tx.send(Job::Flush(reply_tx)).is_err() {
            return Err(KnowledgeError::Store("the learning worker stopped".into()));
        }
        match reply_rx.recv() {
            Ok(None) => Ok(()),
            Ok(Some(e)) => Err(KnowledgeError::Store(format!("updateRelations: {e}"))),
            Err(_) => Err(KnowledgeError::Store("the learning worker stopped".into())),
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
