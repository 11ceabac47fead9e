//! The worker thread: workspace-wide requests (references over the index)
//! run here, so that the main loop answers interactive requests meanwhile.
//! Each job answers its request itself; a job cancelled before it starts is
//! answered `RequestCanceled` instead, and a panic in one is an
//! `InternalError` answer.

use std::collections::HashMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{mpsc, Arc, Mutex};

use lsp_server::{ErrorCode, Message, RequestId, Response};

use crate::handlers::Reply;

/// A request's work, runnable on another thread.
pub type Job = Box<dyn FnOnce() -> Reply + Send>;

/// The answer to a request the client cancelled before it ran.
pub fn cancelled(id: RequestId) -> Response {
    Response::new_err(id, ErrorCode::RequestCanceled as i32, "cancelled".to_string())
}

/// The response `handler` gives to request `id`; a panic in it is an
/// `InternalError` answer naming the method, and the server goes on.
pub fn respond(id: RequestId, method: &str, handler: impl FnOnce() -> Reply) -> Response {
    let result = catch_unwind(AssertUnwindSafe(handler))
        .unwrap_or_else(|_| Err((ErrorCode::InternalError, format!("the server failed on `{method}`"))));
    match result {
        Ok(v) => Response::new_ok(id, v),
        Err((code, msg)) => Response::new_err(id, code as i32, msg),
    }
}

pub struct Worker {
    jobs: mpsc::Sender<(RequestId, String, Job)>,
    /// The jobs queued and not started, and whether each was cancelled.
    queued: Arc<Mutex<HashMap<RequestId, bool>>>,
}

impl Worker {
    /// Starts the thread; answers go to `client`.
    pub fn start(client: crossbeam_channel::Sender<Message>) -> Worker {
        let (jobs, rx) = mpsc::channel::<(RequestId, String, Job)>();
        let queued = Arc::new(Mutex::new(HashMap::new()));
        let seen = queued.clone();
        std::thread::spawn(move || {
            for (id, method, job) in rx {
                let was_cancelled = seen.lock().ok().and_then(|mut q| q.remove(&id)).unwrap_or(false);
                let resp = if was_cancelled { cancelled(id) } else { respond(id, &method, job) };
                if client.send(Message::Response(resp)).is_err() {
                    return;
                }
            }
        });
        Worker { jobs, queued }
    }

    pub fn run(&self, id: RequestId, method: &str, job: Job) {
        if let Ok(mut q) = self.queued.lock() {
            q.insert(id.clone(), false);
        }
        let _ = self.jobs.send((id, method.to_string(), job));
    }

    /// Cancels `id` if its job has not started (other ids are ignored).
    pub fn cancel(&self, id: RequestId) {
        if let Ok(mut q) = self.queued.lock() {
            if let Some(c) = q.get_mut(&id) {
                *c = true;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_queued_job_cancelled_is_answered_cancelled_and_others_are_not_kept() {
        let (tx, rx) = crossbeam_channel::unbounded();
        let w = Worker::start(tx);
        let (go, wait) = mpsc::channel::<()>();
        // The first job holds the thread until released; the second waits.
        w.run(
            RequestId::from(1),
            "a",
            Box::new(move || {
                wait.recv().map(|_| serde_json::json!(1)).map_err(|_| (ErrorCode::InternalError, String::new()))
            }),
        );
        w.run(RequestId::from(2), "b", Box::new(|| Ok(serde_json::json!(2))));
        w.cancel(RequestId::from(2));
        // Ids of no queued job (answered already, or never ours) are ignored.
        w.cancel(RequestId::from(99));
        assert!(!w.queued.lock().unwrap().contains_key(&RequestId::from(99)));
        go.send(()).unwrap();
        let answers: Vec<Response> = (0..2)
            .map(|_| match rx.recv().unwrap() {
                Message::Response(r) => r,
                m => panic!("{m:?}"),
            })
            .collect();
        assert_eq!(answers[0].response_result.as_ref().ok(), Some(&serde_json::json!(1)));
        assert_eq!(answers[1].response_result.as_ref().err().map(|e| e.code), Some(ErrorCode::RequestCanceled as i32));
        assert!(w.queued.lock().unwrap().is_empty());
    }
}
