//! `aor-campaign serve`: a live status page of a database's campaigns, on axum over the
//! project's tokio runtime. It binds to loopback unless told otherwise, and every request
//! must carry the random access token it prints (`?token=...`, then a cookie: see
//! [`guard`], which also keeps other sites from using the controls). Pages read through a
//! read-only connection per request (WAL readers never hold up the workers that write);
//! only the two controls — retry a failed job, cancel a campaign's pending jobs — write,
//! each in one of the store's ordinary transactions.

pub mod charts;
pub mod guard;
pub mod pages;
pub mod view;

use axum::Router;
use axum::extract::{Path as UrlPath, State};
use axum::http::{StatusCode, header};
use axum::response::{Html, IntoResponse, Redirect, Response};
use axum::routing::{get, post};
use rand::RngExt;
use std::net::{IpAddr, SocketAddr};
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Clone, Debug)]
pub struct ServeOptions {
    pub db: PathBuf,
    pub bind: IpAddr,
    pub port: u16,
    /// The token to require (`None`: a fresh random one).
    pub token: Option<String>,
}

#[derive(Clone)]
struct App {
    db: Arc<PathBuf>,
}

/// A fresh access token: 128 random bits as hex.
pub fn new_token() -> String {
    let mut rng = rand::rng();
    (0..16)
        .map(|_| format!("{:02x}", rng.random::<u8>()))
        .collect()
}

/// The page's routes over the database at `db`, requiring `token`.
pub fn router(db: PathBuf, token: String) -> Router {
    let app = App { db: Arc::new(db) };
    let token = guard::Token(Arc::new(token));
    Router::new()
        .route("/", get(campaigns))
        .route("/campaign/{name}", get(campaign))
        .route("/campaign/{name}/{file}", get(export))
        .route("/campaign/{name}/cancel", post(cancel))
        .route("/run/{id}", get(run))
        .route("/run/{id}/retry", post(retry))
        .with_state(app)
        .layer(axum::middleware::from_fn_with_state(token, guard::guard))
}

/// Binds and serves until the process is stopped; prints the URL with its token first.
pub fn serve(options: &ServeOptions) -> anyhow::Result<()> {
    // The schema brought up to date once, by the one read-write open; pages then read.
    crate::store::Store::open(&options.db)?;
    let token = options.token.clone().unwrap_or_else(new_token);
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    runtime.block_on(async {
        let addr = SocketAddr::new(options.bind, options.port);
        let listener = tokio::net::TcpListener::bind(addr)
            .await
            .map_err(|e| anyhow::anyhow!("cannot listen on {addr}: {e}"))?;
        let local = listener.local_addr()?;
        let host = match local.ip() {
            IpAddr::V4(ip) if ip.is_unspecified() => "127.0.0.1".to_string(),
            IpAddr::V6(ip) if ip.is_unspecified() => "[::1]".to_string(),
            IpAddr::V6(ip) => format!("[{ip}]"),
            IpAddr::V4(ip) => ip.to_string(),
        };
        println!(
            "http://{host}:{}/?token={}",
            local.port(),
            guard::query_value(&token)
        );
        eprintln!(
            "serving {} on {local}; every request needs the token above (Ctrl-C stops)",
            options.db.display()
        );
        axum::serve(listener, router(options.db.clone(), token))
            .with_graceful_shutdown(async {
                let _ = tokio::signal::ctrl_c().await;
            })
            .await?;
        Ok(())
    })
}

/// Why a request got no page.
enum Refused {
    NotFound(String),
    Failed(String),
}

impl IntoResponse for Refused {
    fn into_response(self) -> Response {
        let (code, text) = match self {
            Refused::NotFound(what) => (StatusCode::NOT_FOUND, what),
            Refused::Failed(why) => (StatusCode::INTERNAL_SERVER_ERROR, why),
        };
        (
            code,
            [(header::CONTENT_TYPE, "text/plain; charset=utf-8")],
            text,
        )
            .into_response()
    }
}

impl App {
    /// Runs `read` on a read-only store, off the async threads.
    async fn read<T: Send + 'static>(
        &self,
        read: impl FnOnce(&crate::store::Store, &std::path::Path) -> Result<T, Refused> + Send + 'static,
    ) -> Result<T, Refused> {
        let db = self.db.clone();
        tokio::task::spawn_blocking(move || {
            let store = crate::store::Store::open_read_only(&db)
                .map_err(|e| Refused::Failed(e.to_string()))?;
            read(&store, &db)
        })
        .await
        .map_err(|e| Refused::Failed(e.to_string()))?
    }

    /// Runs `write` on a read-write store, off the async threads.
    async fn write<T: Send + 'static>(
        &self,
        write: impl FnOnce(&mut crate::store::Store) -> Result<T, Refused> + Send + 'static,
    ) -> Result<T, Refused> {
        let db = self.db.clone();
        tokio::task::spawn_blocking(move || {
            let mut store =
                crate::store::Store::open(&db).map_err(|e| Refused::Failed(e.to_string()))?;
            write(&mut store)
        })
        .await
        .map_err(|e| Refused::Failed(e.to_string()))?
    }
}

fn failed(e: impl std::fmt::Display) -> Refused {
    Refused::Failed(e.to_string())
}

async fn campaigns(State(app): State<App>) -> Result<Html<String>, Refused> {
    let page = app
        .read(move |store, db| {
            let list = view::campaigns(store, db).map_err(failed)?;
            Ok(pages::campaigns(&list))
        })
        .await?;
    Ok(Html(page))
}

async fn campaign(
    State(app): State<App>,
    UrlPath(name): UrlPath<String>,
) -> Result<Html<String>, Refused> {
    let page = app
        .read(move |store, db| {
            let Some(c) = view::campaign(store, db, &name).map_err(failed)? else {
                return Err(Refused::NotFound(format!("no campaign \"{name}\"")));
            };
            Ok(pages::campaign(&c))
        })
        .await?;
    Ok(Html(page))
}

/// `runs.csv` or `runs.json`: what `aor-campaign export` gives.
async fn export(
    State(app): State<App>,
    UrlPath((name, file)): UrlPath<(String, String)>,
) -> Result<Response, Refused> {
    let (json, kind) = match file.as_str() {
        "runs.json" => (true, "application/json"),
        "runs.csv" => (false, "text/csv; charset=utf-8"),
        _ => return Err(Refused::NotFound(format!("no page {file}"))),
    };
    let body = app
        .read(move |store, _| {
            if !has_campaign(store, &name)? {
                return Err(Refused::NotFound(format!("no campaign \"{name}\"")));
            }
            let rows = crate::report::job_rows(store, Some(&name)).map_err(failed)?;
            Ok(if json {
                crate::report::export::json(&rows)
            } else {
                crate::report::export::csv(&rows)
            })
        })
        .await?;
    Ok(([(header::CONTENT_TYPE, kind)], body).into_response())
}

fn has_campaign(store: &crate::store::Store, name: &str) -> Result<bool, Refused> {
    Ok(store
        .campaigns()
        .map_err(failed)?
        .iter()
        .any(|c| c.name == name))
}

async fn run(State(app): State<App>, UrlPath(id): UrlPath<i64>) -> Result<Html<String>, Refused> {
    let page = app
        .read(move |store, db| {
            let Some(r) = view::run(store, db, id).map_err(failed)? else {
                return Err(Refused::NotFound(format!("no run {id}")));
            };
            Ok(pages::run(&r))
        })
        .await?;
    Ok(Html(page))
}

/// Makes a failed job pending again (a job in another state is left as it is), then
/// back to its page.
async fn retry(State(app): State<App>, UrlPath(id): UrlPath<i64>) -> Result<Redirect, Refused> {
    app.write(move |store| {
        if store.job_detail(id).map_err(failed)?.is_none() {
            return Err(Refused::NotFound(format!("no run {id}")));
        }
        store.retry_job(id).map_err(failed)
    })
    .await?;
    Ok(Redirect::to(&format!("/run/{id}")))
}

async fn cancel(
    State(app): State<App>,
    UrlPath(name): UrlPath<String>,
) -> Result<Redirect, Refused> {
    let campaign = name.clone();
    app.write(move |store| {
        if !has_campaign(store, &campaign)? {
            return Err(Refused::NotFound(format!("no campaign \"{campaign}\"")));
        }
        store.cancel_pending(&campaign).map_err(failed)
    })
    .await?;
    Ok(Redirect::to(&format!(
        "/campaign/{}",
        pages::url_part(&name)
    )))
}
