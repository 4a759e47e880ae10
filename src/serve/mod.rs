//! `aor-campaign serve`: a live status page of a database's campaigns, on axum over the
//! project's tokio runtime. It binds to loopback unless told otherwise, and every request
//! must carry the random access token it prints (`?token=...`). Pages read through a
//! read-only connection per request (WAL readers never hold up the workers that write);
//! only the two controls — retry a failed job, cancel a campaign's pending jobs — write,
//! each in one of the store's ordinary transactions.

pub mod charts;
pub mod pages;
pub mod view;

use axum::Router;
use axum::extract::{Path as UrlPath, Query, State};
use axum::http::{StatusCode, header};
use axum::response::{Html, IntoResponse, Redirect, Response};
use axum::routing::{get, post};
use rand::RngExt;
use serde::Deserialize;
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
    token: Arc<String>,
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
    let app = App {
        db: Arc::new(db),
        token: Arc::new(token),
    };
    Router::new()
        .route("/", get(campaigns))
        .route("/campaign/{name}", get(campaign))
        .route("/campaign/{name}/{file}", get(export))
        .route("/campaign/{name}/cancel", post(cancel))
        .route("/run/{id}", get(run))
        .route("/run/{id}/retry", post(retry))
        .with_state(app)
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
        println!("http://{host}:{}/?token={token}", local.port());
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

#[derive(Deserialize)]
struct Auth {
    token: Option<String>,
}

/// Why a request got no page.
enum Refused {
    NoToken,
    NotFound(String),
    Failed(String),
}

impl IntoResponse for Refused {
    fn into_response(self) -> Response {
        let (code, text) = match self {
            Refused::NoToken => (
                StatusCode::UNAUTHORIZED,
                "this page needs the access token that `aor-campaign serve` printed (?token=...)"
                    .to_string(),
            ),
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
    fn check(&self, auth: &Auth) -> Result<(), Refused> {
        match &auth.token {
            Some(t) if constant_time_eq(t.as_bytes(), self.token.as_bytes()) => Ok(()),
            _ => Err(Refused::NoToken),
        }
    }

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

fn constant_time_eq(a: &[u8], b: &[u8]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

fn failed(e: impl std::fmt::Display) -> Refused {
    Refused::Failed(e.to_string())
}

async fn campaigns(
    State(app): State<App>,
    Query(auth): Query<Auth>,
) -> Result<Html<String>, Refused> {
    app.check(&auth)?;
    let token = app.token.clone();
    let page = app
        .read(move |store, db| {
            let list = view::campaigns(store, db).map_err(failed)?;
            Ok(pages::campaigns(&list, &token))
        })
        .await?;
    Ok(Html(page))
}

async fn campaign(
    State(app): State<App>,
    UrlPath(name): UrlPath<String>,
    Query(auth): Query<Auth>,
) -> Result<Html<String>, Refused> {
    app.check(&auth)?;
    let token = app.token.clone();
    let page = app
        .read(move |store, db| {
            let Some(c) = view::campaign(store, db, &name).map_err(failed)? else {
                return Err(Refused::NotFound(format!("no campaign \"{name}\"")));
            };
            Ok(pages::campaign(&c, &token))
        })
        .await?;
    Ok(Html(page))
}

/// `runs.csv` or `runs.json`: what `aor-campaign export` gives.
async fn export(
    State(app): State<App>,
    UrlPath((name, file)): UrlPath<(String, String)>,
    Query(auth): Query<Auth>,
) -> Result<Response, Refused> {
    app.check(&auth)?;
    let (json, kind) = match file.as_str() {
        "runs.json" => (true, "application/json"),
        "runs.csv" => (false, "text/csv; charset=utf-8"),
        _ => return Err(Refused::NotFound(format!("no page {file}"))),
    };
    let body = app
        .read(move |store, _| {
            if !store
                .campaigns()
                .map_err(failed)?
                .iter()
                .any(|c| c.name == name)
            {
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

async fn run(
    State(app): State<App>,
    UrlPath(id): UrlPath<i64>,
    Query(auth): Query<Auth>,
) -> Result<Html<String>, Refused> {
    app.check(&auth)?;
    let token = app.token.clone();
    let page = app
        .read(move |store, db| {
            let Some(r) = view::run(store, db, id).map_err(failed)? else {
                return Err(Refused::NotFound(format!("no run {id}")));
            };
            Ok(pages::run(&r, &token))
        })
        .await?;
    Ok(Html(page))
}

async fn retry(
    State(app): State<App>,
    UrlPath(id): UrlPath<i64>,
    Query(auth): Query<Auth>,
) -> Result<Redirect, Refused> {
    app.check(&auth)?;
    app.write(move |store| store.retry_job(id).map_err(failed))
        .await?;
    Ok(Redirect::to(&format!("/run/{id}?token={}", app.token)))
}

async fn cancel(
    State(app): State<App>,
    UrlPath(name): UrlPath<String>,
    Query(auth): Query<Auth>,
) -> Result<Redirect, Refused> {
    app.check(&auth)?;
    let campaign = name.clone();
    app.write(move |store| store.cancel_pending(&campaign).map_err(failed))
        .await?;
    Ok(Redirect::to(&format!(
        "/campaign/{}?token={}",
        pages::url_part(&name),
        app.token
    )))
}
