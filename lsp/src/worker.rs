//! The worker thread: workspace-wide requests (references over the index)
//! run here, so that the main loop answers interactive requests meanwhile.
//! Each job answers its request itself; a job cancelled before it starts is
//! answered `RequestCanceled` instead, and a panic in one is an
//! `InternalError` answer.

use std::collections::HashSet;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{mpsc, Arc, Mutex};

use lsp_server::{ErrorCode, Message, RequestId, Response};

use crate::handlers::Reply;

/// A request's work, runnable on another thread.
pub type Job = Box<dyn FnOnce() -> Reply + Send>;

pub struct Worker {
    jobs: mpsc::Sender<(RequestId, String, Job)>,
    cancelled: Arc<Mutex<HashSet<RequestId>>>,
}

impl Worker {
    /// Starts the thread; answers go to `client`.
    pub fn start(client: crossbeam_channel::Sender<Message>) -> Worker {
        let (jobs, rx) = mpsc::channel::<(RequestId, String, Job)>();
        let cancelled = Arc::new(Mutex::new(HashSet::new()));
        let seen = cancelled.clone();
        std::thread::spawn(move || {
            for (id, method, job) in rx {
                let was_cancelled = seen.lock().map(|mut c| c.remove(&id)).unwrap_or(false);
                let resp = if was_cancelled {
                    Response::new_err(id, ErrorCode::RequestCanceled as i32, "cancelled".to_string())
                } else {
                    match catch_unwind(AssertUnwindSafe(job)) {
                        Ok(Ok(v)) => Response::new_ok(id, v),
                        Ok(Err((code, msg))) => Response::new_err(id, code as i32, msg),
                        Err(_) => Response::new_err(
                            id,
                            ErrorCode::InternalError as i32,
                            format!("the server failed on `{method}`"),
                        ),
                    }
                };
                if client.send(Message::Response(resp)).is_err() {
                    return;
                }
            }
        });
        Worker { jobs, cancelled }
    }

    pub fn run(&self, id: RequestId, method: &str, job: Job) {
        let _ = self.jobs.send((id, method.to_string(), job));
    }

    /// Cancels `id` if its job has not started (a later id is harmless: the
    /// set only holds ids of queued jobs the client gave up on).
    pub fn cancel(&self, id: RequestId) {
        if let Ok(mut c) = self.cancelled.lock() {
            c.insert(id);
        }
    }
}
