//! A `find_object` goal client (`geosem ros find TARGET`): send a goal,
//! stream its feedback, wait for the result; optionally cancel it from the
//! feedback callback.

use crate::dds::{self, dds_err, Network, RosError};
use crate::msg::{self, FindObjectFeedback, FindObjectGoal, FindObjectResult};
use futures::{FutureExt, StreamExt};
use ros2_client::action::{ActionClientQosPolicies, GoalStatusEnum};
use ros2_client::{NodeName, NodeOptions, ServiceMapping};
use std::ops::ControlFlow;
use std::time::Duration;

/// How often the client re-checks whether it has matched the server.
const RECHECK: Duration = Duration::from_millis(500);

/// How a goal ended.
#[derive(Debug, Clone, PartialEq)]
pub struct FindOutcome {
    /// `succeeded`, `aborted` or `canceled`.
    pub status: String,
    pub result: FindObjectResult,
}

fn status_name(s: GoalStatusEnum) -> &'static str {
    match s {
        GoalStatusEnum::Succeeded => "succeeded",
        GoalStatusEnum::Canceled => "canceled",
        GoalStatusEnum::Aborted => "aborted",
        GoalStatusEnum::Accepted => "accepted",
        GoalStatusEnum::Executing => "executing",
        GoalStatusEnum::Canceling => "canceling",
        GoalStatusEnum::Unknown => "unknown",
    }
}

async fn within<T>(
    d: Duration,
    what: &str,
    f: impl std::future::Future<Output = T>,
) -> Result<T, RosError> {
    smol::future::FutureExt::or(f.map(Ok), async {
        smol::Timer::after(d).await;
        Err(RosError::Other(format!(
            "timed out after {:.0} s {what}",
            d.as_secs_f64()
        )))
    })
    .await
}

/// Send a `find_object` goal for `target` to the server at `action_name`
/// and wait (at most `timeout`) for its result. `on_feedback` sees each
/// feedback message; returning `Break` cancels the goal. When `timeout`
/// ends first, the goal is canceled before the error returns, so the robot
/// stops and the server takes the next goal.
pub fn find_object(
    network: Network,
    action_name: &str,
    target: &str,
    timeout: Duration,
    mut on_feedback: impl FnMut(&FindObjectFeedback) -> ControlFlow<()>,
) -> Result<FindOutcome, RosError> {
    let context = network.context()?;
    let mut node = context
        .new_node(
            NodeName::new("/", "geosem_find_client").map_err(dds_err)?,
            NodeOptions::new().enable_rosout(false),
        )
        .map_err(dds_err)?;
    let q = dds::action_qos();
    let client = node
        .create_action_client::<FindObjectGoal, FindObjectResult, FindObjectFeedback>(
            ServiceMapping::Enhanced,
            &dds::name(action_name)?,
            &msg::types::find_object(),
            ActionClientQosPolicies {
                goal_service: q.clone(),
                result_service: q.clone(),
                cancel_service: q.clone(),
                feedback_subscription: q,
                status_subscription: dds::latched(),
            },
        )
        .map_err(dds_err)?;
    let spin_task = smol::spawn(node.spinner().map_err(dds_err)?.spin());
    let outcome = smol::block_on(async {
        // ros2-client's wait futures check the match state when created and
        // then wait for a discovery event, but its event channels drop events
        // when full (a burst while a participant is discovered): a future
        // can miss its match and wait for ever. Re-creating them every
        // RECHECK picks the match up from the state.
        let started = std::time::Instant::now();
        loop {
            let matched = smol::future::FutureExt::or(
                async {
                    futures::join!(
                        client.goal_client().wait_for_service(&node),
                        client.result_client().wait_for_service(&node),
                        client.cancel_client().wait_for_service(&node),
                        client.feedback_subscription().wait_for_publisher(&node),
                    );
                    true
                },
                async {
                    smol::Timer::after(RECHECK).await;
                    false
                },
            )
            .await;
            if matched {
                break;
            }
            if started.elapsed() >= timeout {
                return Err(RosError::Other(format!(
                    "timed out after {:.0} s waiting for the find_object server {action_name}",
                    timeout.as_secs_f64()
                )));
            }
        }
        let goal = FindObjectGoal {
            target_class: target.to_string(),
        };
        let (goal_id, response) = within(
            timeout,
            "waiting for the goal response",
            client.async_send_goal(goal),
        )
        .await?
        .map_err(dds_err)?;
        if !response.accepted {
            return Err(RosError::Other(format!(
                "the server rejected the goal {target:?}"
            )));
        }
        let feedback = client.feedback_stream(goal_id);
        let result = client.async_request_result(goal_id).fuse();
        let deadline = FutureExt::fuse(smol::Timer::after(timeout));
        futures::pin_mut!(feedback, result, deadline);
        let mut canceled = false;
        loop {
            futures::select! {
                r = result => {
                    let (status, result) = r.map_err(dds_err)?;
                    return Ok(FindOutcome { status: status_name(status).to_string(), result });
                }
                f = feedback.select_next_some() => match f {
                    Ok(f) => {
                        if on_feedback(&f).is_break() && !canceled {
                            canceled = true;
                            let r = client.async_cancel_goal(goal_id, ros2_client::builtin_interfaces::Time::ZERO).await;
                            log::info!("cancel requested: {r:?}");
                        }
                    }
                    Err(e) => log::warn!("bad feedback: {e:?}"),
                },
                _ = deadline => {
                    let r = within(
                        Duration::from_secs(5),
                        "waiting for the cancel response",
                        client.async_cancel_goal(goal_id, ros2_client::builtin_interfaces::Time::ZERO),
                    )
                    .await;
                    let canceled = match r {
                        Ok(Ok(resp)) => format!("goal canceled ({:?})", resp.return_code),
                        Ok(Err(e)) => format!("the cancel request failed: {e:?}"),
                        Err(e) => e.to_string(),
                    };
                    log::warn!("no result within {:.0} s: {canceled}", timeout.as_secs_f64());
                    return Err(RosError::Other(format!(
                        "no result within {:.0} s ({canceled})",
                        timeout.as_secs_f64()
                    )));
                }
            }
        }
    });
    node.stop_spinner();
    drop(spin_task);
    drop(client);
    drop(node);
    drop(context);
    outcome
}
