//! The per-event label CSV: header `t_us,x,y,p,frame,label`, one row per
//! event in recording order, `p` written as `1` (ON) or `0` (OFF), `label` 0
//! for noise / background and the object id otherwise.
//!
//! Reading accepts extra trailing columns (after the six named ones, e.g. a
//! score column) and ignores them, accepts `\r\n` line ends and a final line
//! without a newline, and skips empty lines. Every error names the file, the
//! 1-based line and column and what was expected there.
//!
//! Writing is hand-rolled integer formatting into a large buffer (several
//! million rows per second) and goes through [`crate::atomic_write`]; a file
//! written while its rows are produced ([`stage_labels_while`]) goes by direct
//! I/O where the file system allows it.

use std::borrow::Borrow;
use std::fs::File;
use std::io::{self, BufRead, BufReader, Write};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use evtrack_core::LabelRow;
use thiserror::Error;

use crate::direct;

/// The exact header of a label file.
pub const LABELS_HEADER: &str = "t_us,x,y,p,frame,label";

const LABEL_COLUMNS: [&str; 6] = ["t_us", "x", "y", "p", "frame", "label"];

/// The file name used in errors from the stream readers (no file involved).
pub const STREAM_NAME: &str = "<stream>";

/// Why a CSV file (labels or tracks) could not be read or written.
#[derive(Debug, Error)]
pub enum CsvError {
    /// The file could not be opened, read or written.
    #[error("{}: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The underlying error.
        #[source]
        source: io::Error,
    },
    /// The file is empty (not even a header).
    #[error("{}: the file is empty; expected the header `{expected}`", file.display())]
    Empty {
        /// The file.
        file: PathBuf,
        /// The header expected.
        expected: &'static str,
    },
    /// The header is not the expected one.
    #[error(
        "{}: line 1: header is `{found}`, expected `{expected}` (extra trailing columns are allowed)",
        file.display()
    )]
    Header {
        /// The file.
        file: PathBuf,
        /// The start of the header line found, escaped ([`preview`]).
        found: String,
        /// The header expected.
        expected: &'static str,
    },
    /// The file is not text (a recording or an image given as a CSV file, say).
    #[error(
        "{}: not a text CSV file: its first line {reason} (it starts `{start}`); expected a CSV file whose first \
         line is the header `{expected}`",
        file.display()
    )]
    NotText {
        /// The file.
        file: PathBuf,
        /// What in the first line is not text: `holds a NUL byte` or `is not UTF-8`.
        reason: &'static str,
        /// The start of the first line, escaped ([`preview`]).
        start: String,
        /// The header expected.
        expected: &'static str,
    },
    /// A data line has too few columns.
    #[error("{}: line {line}: {found} column(s), expected at least {expected} ({header})", file.display())]
    Columns {
        /// The file.
        file: PathBuf,
        /// 1-based line number.
        line: u64,
        /// Columns found.
        found: usize,
        /// Columns expected.
        expected: usize,
        /// The expected header, naming the columns.
        header: &'static str,
    },
    /// A field could not be parsed.
    #[error("{}: line {line}, column {column} (`{name}`): expected {expected}, found `{found}`", file.display())]
    Field {
        /// The file.
        file: PathBuf,
        /// 1-based line number.
        line: u64,
        /// 1-based column number.
        column: usize,
        /// The column's name.
        name: &'static str,
        /// What was expected.
        expected: &'static str,
        /// The start of the text found, escaped ([`preview`]).
        found: String,
    },
    /// A tracks file gives one object two states in one window.
    #[error(
        "{}: line {line}: object {id} is in window {window} a second time (first on line {first_line}): each object \
         has at most one state per window",
        file.display()
    )]
    DuplicateObject {
        /// The tracks file.
        file: PathBuf,
        /// 1-based line of the second state.
        line: u64,
        /// 1-based line of the first state.
        first_line: u64,
        /// The window index.
        window: u32,
        /// The object id.
        id: u32,
    },
    /// A tracks file has objects in a window that the recording it tracks does not have.
    #[error(
        "{}: objects in window {window}, but {of} has {}: the tracks must come from the same recording and window \
         rule",
        file.display(),
        window_range(*windows)
    )]
    NotTheWindows {
        /// The tracks file.
        file: PathBuf,
        /// The largest window index of the file.
        window: u32,
        /// How many windows there are.
        windows: usize,
        /// Where the windows come from, e.g. ``the `frame` column of gt.csv`` or `rec.mat with window rule aps`.
        of: String,
    },
    /// A label file's rows are not the events of the recording it labels.
    #[error("{}: {detail}; a label file holds the recording's events, one row per event, in order", file.display())]
    NotTheEvents {
        /// The label file.
        file: PathBuf,
        /// The first difference: the counts, or the first row that differs and its event.
        detail: String,
    },
}

/// Checks that `rows` (read from the label file `file`) are `events`, in order: the same time,
/// column, row and polarity row by row. The error names the first line that differs (counting the
/// header as line 1, as every error about a CSV file does).
pub fn check_label_rows(rows: &[LabelRow], events: &[evtrack_core::Event], file: &Path) -> Result<(), CsvError> {
    let detail = if rows.len() != events.len() {
        format!("{} data rows, but the recording has {} events", rows.len(), events.len())
    } else if let Some(i) = rows.iter().zip(events).position(|(r, e)| (r.t_us, r.x, r.y, r.p) != (e.t, e.x, e.y, e.p)) {
        let (r, e) = (&rows[i], &events[i]);
        format!(
            "line {} (counting the header as line 1) is the event t_us={} x={} y={} p={}, but the recording's event \
             for that line is t_us={} x={} y={} p={}",
            i + 2,
            r.t_us,
            r.x,
            r.y,
            r.p as u8,
            e.t,
            e.x,
            e.y,
            e.p as u8
        )
    } else {
        return Ok(());
    };
    Err(CsvError::NotTheEvents { file: file.to_path_buf(), detail })
}

/// `4 windows (0 to 3)`, `1 window (0)`, `no windows`.
fn window_range(windows: usize) -> String {
    match windows {
        0 => "no windows".to_string(),
        1 => "1 window (0)".to_string(),
        n => format!("{n} windows (0 to {})", n - 1),
    }
}

impl CsvError {
    /// The same error, naming `file` instead of the stream placeholder.
    pub fn with_file(mut self, path: &Path) -> Self {
        let f = match &mut self {
            CsvError::Io { file, .. }
            | CsvError::Empty { file, .. }
            | CsvError::Header { file, .. }
            | CsvError::NotText { file, .. }
            | CsvError::Columns { file, .. }
            | CsvError::Field { file, .. }
            | CsvError::DuplicateObject { file, .. }
            | CsvError::NotTheWindows { file, .. }
            | CsvError::NotTheEvents { file, .. } => file,
        };
        *f = path.to_path_buf();
        self
    }

    pub(crate) fn io(source: io::Error) -> Self {
        CsvError::Io { file: PathBuf::from(STREAM_NAME), source }
    }
}

/// Appends the decimal digits of `v`.
#[inline]
pub(crate) fn push_u64(buf: &mut Vec<u8>, v: u64) {
    let mut tmp = [0u8; 20];
    let start = digits_before(&mut tmp, 20, v);
    buf.extend_from_slice(&tmp[start..]);
}

/// Two decimal digits per entry, `00` to `99`.
const PAIRS: &[u8; 200] = b"\
0001020304050607080910111213141516171819\
2021222324252627282930313233343536373839\
4041424344454647484950515253545556575859\
6061626364656667686970717273747576777879\
8081828384858687888990919293949596979899";

/// Writes the decimal digits of `v` ending just before `end` in `buf`; returns where they start.
#[inline]
fn digits_before(buf: &mut [u8], mut end: usize, mut v: u64) -> usize {
    while v >= 100 {
        let d = (v % 100) as usize * 2;
        v /= 100;
        buf[end - 2..end].copy_from_slice(&PAIRS[d..d + 2]);
        end -= 2;
    }
    if v >= 10 {
        let d = v as usize * 2;
        buf[end - 2..end].copy_from_slice(&PAIRS[d..d + 2]);
        end - 2
    } else {
        buf[end - 1] = b'0' + v as u8;
        end - 1
    }
}

/// The numbers below 1000: entry `v` holds the digits left-aligned, then the digit count in the
/// last byte.
const SMALL: [[u8; 4]; 1000] = {
    let mut t = [[0u8; 4]; 1000];
    let mut v = 0;
    while v < 1000 {
        let d = [b'0' + (v / 100) as u8, b'0' + (v / 10 % 10) as u8, b'0' + (v % 10) as u8];
        let n = if v >= 100 {
            3
        } else if v >= 10 {
            2
        } else {
            1
        };
        let mut i = 0;
        while i < n {
            t[v][i] = d[3 - n + i];
            i += 1;
        }
        t[v][3] = n as u8;
        v += 1;
    }
    t
};

/// Writes the decimal digits of `v` from `at` in `buf`; returns where they end. Below 1000 a
/// table entry is copied whole (four bytes, one store) and the end moved by its digit count, so
/// varying lengths cost no branch; the bytes after the digits are left for the caller to
/// overwrite.
#[inline(always)]
fn small_after(buf: &mut [u8], at: usize, v: u64) -> usize {
    if v < 1000 {
        let e = &SMALL[v as usize];
        buf[at..at + 4].copy_from_slice(e);
        at + e[3] as usize
    } else {
        let mut t = [0u8; 20];
        let s = digits_before(&mut t, 20, v);
        buf[at..at + 20 - s].copy_from_slice(&t[s..]);
        at + 20 - s
    }
}

/// Labels below this have their row's tail (`,frame,label` and the line end) kept by
/// [`RowScratch`] for the current frame.
const TAILS: usize = 16;

/// What [`put_row`] keeps from row to row.
/// - The last time's text, so that a time sharing all but its last two digits with the last one
///   (the same `t / 100`: consecutive events mostly are microseconds apart) is written as that
///   text, then its own last two digits over it (two stores into the row, nothing read back: a
///   text updated in memory and read back at once stalls on store forwarding).
/// - The tails `,frame,label\n` of the last frame's rows by label (a frame's rows come together
///   and carry a few labels), each stored whole: one 16-byte copy instead of two numbers.
#[derive(Clone)]
struct RowScratch {
    /// The last time's text, first character first (when it has at most 16).
    time: [u8; 16],
    /// Its length.
    len: usize,
    /// The last time's `t / 100` when it was at least 100 and its text fits `time` (so its
    /// digit count is fixed by it), else `u64::MAX`.
    high: u64,
    /// Per label below [`TAILS`], its tail (length in the last byte) for the frame in the low 32
    /// bits of its key (bit 32 set once built).
    tails: [[u8; 16]; TAILS],
    tail_keys: [u64; TAILS],
}

impl RowScratch {
    fn new() -> Self {
        Self { time: [0; 16], len: 0, high: u64::MAX, tails: [[0; 16]; TAILS], tail_keys: [0; TAILS] }
    }

    /// The tail of a row of `frame` with `label` (length in its last byte) when `label < TAILS`
    /// (built at its first use in the frame).
    #[inline(always)]
    fn tail(&mut self, frame: u32, label: u32) -> Option<&[u8; 16]> {
        let l = label as usize;
        if l >= TAILS {
            return None;
        }
        let key = frame as u64 | 1 << 32;
        if self.tail_keys[l] != key {
            // `,` + at most 10 digits + `,` + at most 2 digits + `\n`: at most 15 bytes
            let mut t = [0u8; 32];
            t[0] = b',';
            let at = small_after(&mut t, 1, frame as u64);
            t[at] = b',';
            let at = small_after(&mut t, at + 1, label as u64);
            t[at] = b'\n';
            let e = &mut self.tails[l];
            e.copy_from_slice(&t[..16]);
            e[15] = (at + 1) as u8;
            self.tail_keys[l] = key;
        }
        Some(&self.tails[l])
    }
}

/// One row as `t_us,x,y,p,frame,label\n` at the start of `out` (a row is at most 57 bytes):
/// the time as one 16-byte store and its last two digits (or its digits, past 16 characters),
/// the coordinates stored in place (a number below 1000 as one 4-byte store, the next field
/// overwriting its spare bytes), and the tail ([`RowScratch::tail`]) as one 16-byte store;
/// returns the row's length.
#[inline(always)]
fn put_row(out: &mut [u8; 64], r: &LabelRow, s: &mut RowScratch) -> usize {
    let t = r.t_us;
    let high = t as u64 / 100;
    if t >= 100 && high == s.high {
        let d = (t as u64 - high * 100) as usize * 2;
        out[..16].copy_from_slice(&s.time);
        out[s.len - 2..s.len].copy_from_slice(&PAIRS[d..d + 2]);
    } else {
        let mut tmp = [0u8; 24];
        let mut start = digits_before(&mut tmp, 24, t.unsigned_abs());
        if t < 0 {
            start -= 1;
            tmp[start] = b'-';
        }
        s.len = 24 - start;
        if s.len <= 16 {
            s.time = [0; 16];
            s.time[..s.len].copy_from_slice(&tmp[start..]);
            s.high = if t >= 100 { high } else { u64::MAX };
            out[..16].copy_from_slice(&s.time);
        } else {
            // (then every row comes here: `high` stops the shortcut)
            s.high = u64::MAX;
            out[..s.len].copy_from_slice(&tmp[start..]);
        }
    }
    let mut at = s.len;
    out[at] = b',';
    at = small_after(out, at + 1, r.x as u64);
    out[at] = b',';
    at = small_after(out, at + 1, r.y as u64);
    out[at] = b',';
    out[at + 1] = b'0' + r.p as u8;
    at += 2;
    if let Some(tail) = s.tail(r.frame, r.label) {
        out[at..at + 16].copy_from_slice(tail);
        return at + tail[15] as usize;
    }
    out[at] = b',';
    at = small_after(out, at + 1, r.frame as u64);
    out[at] = b',';
    at = small_after(out, at + 1, r.label as u64);
    out[at] = b'\n';
    at + 1
}

/// Writes the header and one line per row to `w` (not flushed). `rows` is a slice of rows or any
/// iterator of them (so that a caller can stream rows without collecting them first).
pub fn write_labels_to<W: Write, R: Borrow<LabelRow>>(mut w: W, rows: impl IntoIterator<Item = R>) -> io::Result<()> {
    let mut lw = LabelsWriter::new();
    lw.rows(&mut w, rows)?;
    lw.finish(&mut w)
}

/// Writes the label file `path` atomically while `produce` runs: `produce` hands the rows to the
/// [`LabelSink`] as they become known (in file order), and the file appears, complete, once it
/// returns `Ok`. When `produce` fails, or writing does, no file is left; a write error (say, a
/// full disk) is the error returned, as [`CsvError::Io`] naming `path`, even when `produce`
/// then stopped with an error of its own.
pub fn write_labels_while<T, E: From<CsvError>>(
    path: &Path,
    produce: impl FnOnce(&mut LabelSink<'_>) -> Result<T, E>,
) -> Result<T, E> {
    let (t, staged) = stage_labels_while(path, produce)?;
    staged.commit().map_err(|source| E::from(CsvError::Io { file: path.to_path_buf(), source }))?;
    Ok(t)
}

/// [`write_labels_while`] up to the rename ([`crate::stage_write`]): the complete label file,
/// which appears at `path` on [`crate::Staged::commit`] (with the other outputs of a run, say).
///
/// The file is written by direct I/O where the file system allows it (see `direct.rs`): full
/// 1 MiB chunks go to two more threads that write them without the page cache (they wait on
/// the disk, they compute next to nothing), so that the rows' formatting is the only work the
/// producer's thread does for the file, and the data are on the disk as the run ends. Elsewhere
/// the file is written through the page cache, and synced as it grows: every 400,000 rows
/// (about 9 MB) a second thread syncs what has been written so far, so that the final sync
/// has only the last rows left. A label file of a DVSMOTION20-sized run is 136 MB; writing it
/// through the page cache took as much CPU as formatting it, and its sync 0.3 s after the run.
/// An error of those writes or syncs fails the write as the final sync's would.
pub fn stage_labels_while<T, E: From<CsvError>>(
    path: &Path,
    produce: impl FnOnce(&mut LabelSink<'_>) -> Result<T, E>,
) -> Result<(T, crate::Staged), E> {
    stage_labels_with(path, produce, true)
}

/// [`stage_labels_while`], by direct I/O only if `allow_direct` (and the file system allows it).
fn stage_labels_with<T, E: From<CsvError>>(
    path: &Path,
    produce: impl FnOnce(&mut LabelSink<'_>) -> Result<T, E>,
    allow_direct: bool,
) -> Result<(T, crate::Staged), E> {
    let mut produced = None;
    let mut write_error = None;
    let written = crate::atomic::stage_write_at(path, |tmp, w| {
        // by direct I/O, or through the page cache with syncs as the file grows
        let direct = if allow_direct { direct::Direct::open(tmp, w.get_ref().try_clone()?) } else { None };
        let writer = match direct {
            Some(d) => Writer::Direct(d),
            None => Writer::Cached(WriteBehind::new(w.get_ref().try_clone()?)),
        };
        std::thread::scope(|scope| {
            let out = match &writer {
                Writer::Direct(d) => SinkOut::Direct(d.start(scope)),
                Writer::Cached(b) => SinkOut::Cached { w, behind: b.start(scope), synced_at: 0 },
            };
            let mut sink = LabelSink { out, rows: LabelsWriter::new(), written: 0, error: None };
            let r = produce(&mut sink);
            let LabelSink { out, rows, error, .. } = sink;
            let finished = match (&r, error) {
                (_, Some(e)) => {
                    write_error = Some(io::Error::new(e.kind(), e.to_string()));
                    Err(e)
                }
                (Ok(_), None) => match out {
                    SinkOut::Cached { w, .. } => rows.finish(w),
                    SinkOut::Direct(chunks) => chunks.finish(rows.buf, rows.base, rows.pos),
                },
                (Err(_), None) => Err(io::Error::other("the labels' producer failed")),
            };
            // (the other thread ends once its sender is gone, `out` dropped by now; the scope
            // waits for it)
            produced = Some(r);
            finished
        })?;
        match writer {
            Writer::Direct(_) => Ok(()),
            Writer::Cached(b) => b.result(),
        }
    });
    let io_error = |source| E::from(CsvError::Io { file: path.to_path_buf(), source });
    if let Some(e) = write_error {
        return Err(io_error(e));
    }
    match (produced, written) {
        (Some(Err(e)), _) => Err(e),
        (_, Err(e)) => Err(io_error(e)),
        (Some(Ok(t)), Ok(staged)) => Ok((t, staged)),
        // (stage_write succeeds only after running its closure)
        (None, Ok(_)) => Err(io_error(io::Error::other("nothing was written"))),
    }
}

/// How [`stage_labels_while`] writes the file: by direct I/O, or through the page cache with
/// [`WriteBehind`]'s syncs.
enum Writer {
    Direct(direct::Direct),
    Cached(WriteBehind),
}

/// Rows between two of [`stage_labels_while`]'s syncs while the rows are produced (about 9 MB).
const WRITE_BEHIND_ROWS: usize = 400_000;

/// The syncs of a file being written, on a thread of their own ([`stage_labels_while`]): each
/// signal asks for one (signals that arrive during a sync are served by the next), and the first
/// error is kept for [`WriteBehind::result`] (a failed sync's error is reported once, and then
/// no longer by the final sync, which shares the open file).
struct WriteBehind {
    file: File,
    error: std::sync::Mutex<Option<io::Error>>,
}

impl WriteBehind {
    fn new(file: File) -> Self {
        Self { file, error: std::sync::Mutex::new(None) }
    }

    /// Starts the thread in `scope`; it syncs on every signal and ends when the sender is dropped.
    fn start<'s>(&'s self, scope: &'s std::thread::Scope<'s, '_>) -> std::sync::mpsc::Sender<()> {
        let (tx, rx) = std::sync::mpsc::channel::<()>();
        scope.spawn(move || {
            while rx.recv().is_ok() {
                while rx.try_recv().is_ok() {}
                if let Err(e) = self.file.sync_data() {
                    self.error.lock().unwrap_or_else(std::sync::PoisonError::into_inner).get_or_insert(e);
                }
            }
        });
        tx
    }

    /// The first error of the syncs, if any.
    fn result(self) -> io::Result<()> {
        match self.error.into_inner().unwrap_or_else(std::sync::PoisonError::into_inner) {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

/// Where [`write_labels_while`]'s producer puts the rows.
pub struct LabelSink<'a> {
    out: SinkOut<'a>,
    rows: LabelsWriter,
    written: usize,
    error: Option<io::Error>,
}

/// Where a [`LabelSink`]'s chunks go.
enum SinkOut<'a> {
    /// Through the page cache, into the file writer; [`WriteBehind`]'s thread signalled every
    /// [`WRITE_BEHIND_ROWS`] rows (`synced_at`: rows written at the last signal).
    Cached { w: &'a mut io::BufWriter<std::fs::File>, behind: std::sync::mpsc::Sender<()>, synced_at: usize },
    /// By direct I/O, from the writing thread.
    Direct(direct::Chunks<'a>),
}

impl LabelSink<'_> {
    /// Appends `rows`; [`ControlFlow::Break`] once writing has failed (nothing more is written:
    /// the producer should stop, and [`write_labels_while`] reports the error). The result is
    /// what a per-window callback such as `evtrack_track::run_with_sink`'s returns.
    pub fn push<R: Borrow<LabelRow>>(&mut self, rows: impl IntoIterator<Item = R>) -> ControlFlow<()> {
        if self.error.is_none() {
            let r = match &mut self.out {
                SinkOut::Cached { w, .. } => self.rows.rows(w, rows),
                SinkOut::Direct(chunks) => self.rows.rows_with(rows, &mut |buf, at, len| chunks.send(buf, at, len)),
            };
            match r {
                Ok(n) => self.written += n,
                Err(e) => self.error = Some(e),
            }
            if let SinkOut::Cached { behind, synced_at, .. } = &mut self.out
                && self.written - *synced_at >= WRITE_BEHIND_ROWS
            {
                *synced_at = self.written;
                // (the rows still in the file writer's buffer are synced next time; a thread
                // that has stopped cannot fail the write: its error is kept)
                let _ = behind.send(());
            }
        }
        if self.error.is_none() { ControlFlow::Continue(()) } else { ControlFlow::Break(()) }
    }

    /// [`LabelSink::push`] of each run of rows in turn (stopping at the first that breaks): for
    /// rows that come in runs (a run's rows formatted through a plain iterator go faster than
    /// through one flattened over the runs).
    pub fn push_runs<R: Borrow<LabelRow>, I: IntoIterator<Item = R>>(
        &mut self,
        runs: impl IntoIterator<Item = I>,
    ) -> ControlFlow<()> {
        runs.into_iter().try_for_each(|rows| self.push(rows))
    }

    /// Rows appended so far (the header not counted).
    pub fn rows_written(&self) -> usize {
        self.written
    }
}

/// Where [`LabelsWriter::rows_with`] passes a full chunk: the buffer, the chunk's start in it and
/// its length.
type Flush<'f> = dyn FnMut(&mut Vec<u8>, usize, usize) -> io::Result<()> + 'f;

/// A label file written piece by piece: [`LabelsWriter::rows`] as often as rows come (for
/// example after every window of a run), then [`LabelsWriter::finish`]. The bytes are those of
/// [`write_labels_to`] with all the rows at once, however they are split.
pub struct LabelsWriter {
    /// A buffer of [`direct::aligned_buffer`]: 1 MiB chunks from `base` (block-aligned, so that
    /// a chunk can be written by direct I/O as it is), the rows written in place; a row starts
    /// below `CHUNK` and takes at most 64 bytes. Full chunks are passed on exactly (the row that
    /// crosses the end is carried over to the next).
    buf: Vec<u8>,
    base: usize,
    pos: usize,
    scratch: RowScratch,
}

impl LabelsWriter {
    const CHUNK: usize = 1 << 20;

    /// A writer holding the header line.
    pub fn new() -> Self {
        let mut buf = direct::aligned_buffer(Self::CHUNK + 64);
        let base = direct::start(&buf);
        let header = LABELS_HEADER.len();
        buf[base..base + header].copy_from_slice(LABELS_HEADER.as_bytes());
        buf[base + header] = b'\n';
        Self { buf, base, pos: header + 1, scratch: RowScratch::new() }
    }

    /// Formats `rows` (a slice or an iterator), passing every full chunk on to `w`; returns how
    /// many rows there were.
    pub fn rows<W: Write, R: Borrow<LabelRow>>(
        &mut self,
        w: &mut W,
        rows: impl IntoIterator<Item = R>,
    ) -> io::Result<usize> {
        self.rows_with(rows, &mut |buf: &mut Vec<u8>, at: usize, len: usize| w.write_all(&buf[at..at + len]))
    }

    /// [`LabelsWriter::rows`], every full chunk `buf[at..at + CHUNK]` passed to `flush`, which
    /// may put another buffer of the same size in `buf` (the chunk then starts where
    /// [`direct::start`] says).
    fn rows_with<R: Borrow<LabelRow>>(
        &mut self,
        rows: impl IntoIterator<Item = R>,
        flush: &mut Flush<'_>,
    ) -> io::Result<usize> {
        let (mut base, mut pos) = (self.base, self.pos);
        // (a local copy: stores into the buffer cannot then alias it, so it stays in registers)
        let mut scratch = self.scratch.clone();
        let mut n = 0;
        for r in rows {
            n += 1;
            let out: &mut [u8; 64] = (&mut self.buf[base + pos..base + pos + 64]).try_into().expect("64 bytes");
            pos += put_row(out, r.borrow(), &mut scratch);
            if pos >= Self::CHUNK {
                let mut carry = [0u8; 64];
                let extra = pos - Self::CHUNK;
                carry[..extra].copy_from_slice(&self.buf[base + Self::CHUNK..base + pos]);
                if let Err(e) = flush(&mut self.buf, base, Self::CHUNK) {
                    self.pos = 0;
                    self.scratch = scratch;
                    return Err(e);
                }
                base = direct::start(&self.buf);
                self.base = base;
                self.buf[base..base + extra].copy_from_slice(&carry[..extra]);
                pos = extra;
            }
        }
        self.pos = pos;
        self.scratch = scratch;
        Ok(n)
    }

    /// Passes the rest on to `w` (not flushed).
    pub fn finish<W: Write>(self, w: &mut W) -> io::Result<()> {
        w.write_all(&self.buf[self.base..self.base + self.pos])
    }
}

impl Default for LabelsWriter {
    fn default() -> Self {
        Self::new()
    }
}

/// Writes a label file atomically (header [`LABELS_HEADER`], one row per entry of `rows`, a slice
/// or an iterator of rows).
pub fn write_labels<R: Borrow<LabelRow>>(path: &Path, rows: impl IntoIterator<Item = R>) -> Result<(), CsvError> {
    // (as a file written while produced, so by direct I/O where it can; a failed push is the
    // write error returned)
    write_labels_while(path, |sink| -> Result<(), CsvError> {
        let _ = sink.push(rows);
        Ok(())
    })
}

/// Splits a line (without its line end) at commas.
pub(crate) fn fields(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|&b| b == b',')
}

/// Strips a trailing `\n` / `\r\n`.
pub(crate) fn trim_eol(mut line: &[u8]) -> &[u8] {
    if let [rest @ .., b'\n'] = line {
        line = rest;
    }
    if let [rest @ .., b'\r'] = line {
        line = rest;
    }
    line
}

/// The most characters of a file's text that an error shows ([`preview`]).
pub const PREVIEW_CHARS: usize = 40;

/// How an error shows text read from a file: at most its first [`PREVIEW_CHARS`] characters,
/// `...` after them when there are more; control characters escaped as Rust does (`\0`, `\t`,
/// `\u{1b}`), bytes that are not UTF-8 as `\xNN`. A binary file's bytes never reach the terminal.
pub fn preview(bytes: &[u8]) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let mut n = 0;
    for chunk in bytes.utf8_chunks() {
        let chars = chunk.valid().chars().map(Ok).chain(chunk.invalid().iter().map(|&b| Err(b)));
        for c in chars {
            if n == PREVIEW_CHARS {
                out.push_str("...");
                return out;
            }
            n += 1;
            match c {
                Ok(c) if c.is_control() => out.extend(c.escape_debug()),
                Ok(c) => out.push(c),
                Err(b) => {
                    let _ = write!(out, "\\x{b:02x}");
                }
            }
        }
    }
    out
}

/// Why `line` is not text, if it is not: it holds a NUL byte, or bytes that are not UTF-8.
fn not_text(line: &[u8]) -> Option<&'static str> {
    if line.contains(&0) {
        Some("holds a NUL byte")
    } else if std::str::from_utf8(line).is_err() {
        Some("is not UTF-8")
    } else {
        None
    }
}

/// Checks that a header line starts with `columns` (extra columns allowed).
pub(crate) fn check_header(line: &[u8], columns: &[&str], expected: &'static str) -> Result<(), CsvError> {
    let line = trim_eol(line);
    let line = line.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(line);
    let found: Vec<&[u8]> = fields(line).collect();
    let ok = found.len() >= columns.len() && columns.iter().zip(&found).all(|(c, f)| c.as_bytes() == f.trim_ascii());
    if ok {
        Ok(())
    } else if let Some(reason) = not_text(line) {
        Err(CsvError::NotText { file: PathBuf::from(STREAM_NAME), reason, start: preview(line), expected })
    } else {
        Err(CsvError::Header { file: PathBuf::from(STREAM_NAME), found: preview(line), expected })
    }
}

pub(crate) fn field_error(
    line: u64,
    column: usize,
    name: &'static str,
    expected: &'static str,
    found: &[u8],
) -> CsvError {
    CsvError::Field { file: PathBuf::from(STREAM_NAME), line, column, name, expected, found: preview(found) }
}

/// Parses an unsigned decimal integer no larger than `max`.
#[inline]
pub(crate) fn parse_u64(s: &[u8], max: u64) -> Option<u64> {
    let s = s.trim_ascii();
    if s.is_empty() || s.len() > 20 {
        return None;
    }
    let mut v: u64 = 0;
    for &b in s {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            return None;
        }
        v = v.checked_mul(10)?.checked_add(d as u64)?;
    }
    (v <= max).then_some(v)
}

/// Parses a signed decimal integer.
#[inline]
pub(crate) fn parse_i64(s: &[u8]) -> Option<i64> {
    let s = s.trim_ascii();
    match s.split_first() {
        Some((b'-', rest)) => {
            let v = parse_u64(rest, i64::MAX as u64 + 1)?;
            Some((v as i64).wrapping_neg())
        }
        Some((b'+', rest)) => parse_u64(rest, i64::MAX as u64).map(|v| v as i64),
        _ => parse_u64(s, i64::MAX as u64).map(|v| v as i64),
    }
}

/// Parses one data line (without line end) of a label file.
fn parse_label_line(line: &[u8], lineno: u64) -> Result<LabelRow, CsvError> {
    let mut it = fields(line);
    let mut next = |column: usize| {
        it.next().ok_or_else(|| CsvError::Columns {
            file: PathBuf::from(STREAM_NAME),
            line: lineno,
            found: column - 1,
            expected: LABEL_COLUMNS.len(),
            header: LABELS_HEADER,
        })
    };
    let t = next(1)?;
    let x = next(2)?;
    let y = next(3)?;
    let p = next(4)?;
    let frame = next(5)?;
    let label = next(6)?;
    let t_us = parse_i64(t).ok_or_else(|| field_error(lineno, 1, "t_us", "an integer time in microseconds", t))?;
    let x = parse_u64(x, u16::MAX as u64)
        .ok_or_else(|| field_error(lineno, 2, "x", "an integer column 0..=65535", x))? as u16;
    let y =
        parse_u64(y, u16::MAX as u64).ok_or_else(|| field_error(lineno, 3, "y", "an integer row 0..=65535", y))? as u16;
    let p = match p.trim_ascii() {
        b"1" => true,
        b"0" => false,
        _ => return Err(field_error(lineno, 4, "p", "1 (ON) or 0 (OFF)", p)),
    };
    let frame = parse_u64(frame, u32::MAX as u64)
        .ok_or_else(|| field_error(lineno, 5, "frame", "a window index 0..=4294967295", frame))? as u32;
    let label = parse_u64(label, u32::MAX as u64)
        .ok_or_else(|| field_error(lineno, 6, "label", "an object id 0..=4294967295 (0 = noise)", label))?
        as u32;
    Ok(LabelRow { t_us, x, y, p, frame, label })
}

/// The most bytes of a header line read before it is checked ([`read_rows`]).
const MAX_HEADER_BYTES: u64 = 64 << 10;

/// Reads a CSV stream of evtrack's own files: checks the header against
/// `columns` (the full header text is `expected`), then parses every non-empty
/// line with `parse(line, line_number)`. Shared by the label and track readers.
pub(crate) fn read_rows<R: BufRead, T>(
    mut r: R,
    columns: &[&str],
    expected: &'static str,
    mut parse: impl FnMut(&[u8], u64) -> Result<T, CsvError>,
) -> Result<Vec<T>, CsvError> {
    let mut line = Vec::with_capacity(256);
    // The header is judged on at most its first MAX_HEADER_BYTES: a binary file given as a CSV
    // may hold no line end for gigabytes.
    if io::Read::take(&mut r, MAX_HEADER_BYTES).read_until(b'\n', &mut line).map_err(CsvError::io)? == 0 {
        return Err(CsvError::Empty { file: PathBuf::from(STREAM_NAME), expected });
    }
    check_header(&line, columns, expected)?;
    if line.last() != Some(&b'\n') {
        // the rest of a header of valid columns and a great many extra ones
        r.read_until(b'\n', &mut line).map_err(CsvError::io)?;
    }
    let mut rows = Vec::new();
    let mut lineno = 1u64;
    loop {
        line.clear();
        if r.read_until(b'\n', &mut line).map_err(CsvError::io)? == 0 {
            break;
        }
        lineno += 1;
        let l = trim_eol(&line);
        if l.is_empty() {
            continue;
        }
        rows.push(parse(l, lineno)?);
    }
    Ok(rows)
}

/// Reads a label file from a stream. Errors name [`STREAM_NAME`] as the file.
pub fn read_labels_from<R: BufRead>(r: R) -> Result<Vec<LabelRow>, CsvError> {
    read_rows(r, &LABEL_COLUMNS, LABELS_HEADER, parse_label_line)
}

/// Reads a label file. Errors name `path`, the line and the column.
pub fn read_labels(path: &Path) -> Result<Vec<LabelRow>, CsvError> {
    let file = File::open(path).map_err(|source| CsvError::Io { file: path.to_path_buf(), source })?;
    read_labels_from(BufReader::with_capacity(1 << 20, file)).map_err(|e| e.with_file(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_formatted_like_display() {
        let rows = [
            LabelRow { t_us: 0, x: 0, y: 0, p: false, frame: 0, label: 0 },
            LabelRow { t_us: -1, x: 9, y: 10, p: true, frame: 99, label: 100 },
            LabelRow { t_us: i64::MIN, x: u16::MAX, y: 345, p: true, frame: u32::MAX, label: u32::MAX },
            LabelRow { t_us: i64::MAX, x: 1234, y: 259, p: false, frame: 12_345, label: 7 },
        ];
        let mut out = Vec::new();
        write_labels_to(&mut out, rows).unwrap();
        let mut want = format!("{LABELS_HEADER}\n");
        for r in &rows {
            want += &format!("{},{},{},{},{},{}\n", r.t_us, r.x, r.y, r.p as u8, r.frame, r.label);
        }
        assert_eq!(String::from_utf8(out).unwrap(), want);
        // every small value (the table) and its neighbours past 999, in every field, with the
        // other fields' lengths varying
        let rows: Vec<LabelRow> = (0..1100u32)
            .map(|v| LabelRow {
                t_us: v as i64 * 7919,
                x: v as u16,
                y: (1099 - v) as u16,
                p: v % 2 == 0,
                frame: (v * 37) % 1100,
                label: v,
            })
            .collect();
        let mut out = Vec::new();
        write_labels_to(&mut out, &rows).unwrap();
        let mut want = format!("{LABELS_HEADER}\n");
        for r in &rows {
            want += &format!("{},{},{},{},{},{}\n", r.t_us, r.x, r.y, r.p as u8, r.frame, r.label);
        }
        assert_eq!(String::from_utf8(out).unwrap(), want);
        // times in runs sharing t / 100, across hundreds, digit counts and signs, backwards too
        let mut times: Vec<i64> = vec![0, 1, 99, 100, 101, 150, 199, 200, 200, 99, 100, 5, -5, -100, -101, 100];
        times.extend([998, 999, 1000, 1001, 99_999, 100_000, 100_099, 100_100, 100_000, 99_999, 7, 7]);
        let mut t = 0i64;
        for i in 0..5000 {
            t += [0, 1, 1, 2, 3, 17, 40, 99, 101, 1000, 12_345][i * 7 % 11];
            times.push(t);
        }
        times.extend([i64::MAX - 1, i64::MAX, i64::MIN, i64::MIN + 1, 1 << 40]);
        // texts of 15 to 17 characters: the shortcut's 16-byte limit, with runs on both sides
        let e15 = 1_000_000_000_000_000i64;
        times.extend([e15 - 2, e15 - 1, e15, e15 + 1, e15 + 99, e15 + 100, 10 * e15 - 1, 10 * e15, 10 * e15 + 1]);
        times.extend([10 * e15 + 2, -(e15 / 10) - 1, -(e15 / 10), -e15 + 1, -e15, -e15 - 1, e15 - 1, e15 - 1]);
        // past the 1 MiB chunks: rows of about 45 bytes
        times.extend((0..80_000i64).map(|i| 1_000_000_000_000 + 37 * i));
        let rows: Vec<LabelRow> =
            times.iter().enumerate().map(|(i, &t)| row(t, i as u16, 2, true, 3, i as u32 * 7)).collect();
        let mut out = Vec::new();
        write_labels_to(&mut out, &rows).unwrap();
        assert!(out.len() > 2 << 20, "{} bytes: more than two chunks", out.len());
        let mut want = format!("{LABELS_HEADER}\n");
        for r in &rows {
            want += &format!("{},{},2,1,3,{}\n", r.t_us, r.x, r.label);
        }
        assert_eq!(String::from_utf8(out).unwrap(), want);
        // the kept tails (`,frame,label\n` by label below TAILS, for the last frame of each):
        // frames left and come back to, labels around TAILS, the widest frame, long runs
        let mut tails = Vec::new();
        for (f, l) in [(0, 0), (0, 1), (1, 0), (0, 1), (0, 0), (u32::MAX, 15), (u32::MAX, 15), (u32::MAX, 16)] {
            tails.push((f, l));
        }
        for i in 0..3000u32 {
            tails.push(([7, 7, 8, 123_456, 7][(i / 500) as usize % 5], i * 13 % 19));
        }
        tails.push((0, 1));
        let tail_rows: Vec<LabelRow> =
            tails.iter().enumerate().map(|(i, &(f, l))| row(1000 + i as i64, 1, 2, false, f, l)).collect();
        let mut out = Vec::new();
        write_labels_to(&mut out, &tail_rows).unwrap();
        let mut want_tails = format!("{LABELS_HEADER}\n");
        for r in &tail_rows {
            want_tails += &format!("{},1,2,0,{},{}\n", r.t_us, r.frame, r.label);
        }
        assert_eq!(String::from_utf8(out).unwrap(), want_tails);
        // the same bytes written piece by piece (empty pieces, single rows, pieces across chunks)
        let mut pieces = Vec::new();
        let mut lw = LabelsWriter::new();
        let mut at = 0;
        for len in [0usize, 1, 1, 0, 2, 13, 999, 40_000, 0, 3, 50_000].iter().cycle() {
            let end = (at + len).min(rows.len());
            lw.rows(&mut pieces, &rows[at..end]).unwrap();
            at = end;
            if at == rows.len() {
                break;
            }
        }
        lw.finish(&mut pieces).unwrap();
        assert!(String::from_utf8(pieces).unwrap() == want, "piecewise writing changed the bytes");
        for v in [0u64, 7, 10, 99, 100, 12_345, u64::MAX] {
            let mut b = Vec::new();
            push_u64(&mut b, v);
            assert_eq!(b, v.to_string().into_bytes());
        }
    }

    #[test]
    fn written_while_produced_or_not_at_all() {
        let dir = tempfile::tempdir().unwrap();
        let rows: Vec<LabelRow> = (0..3000).map(|i| row(10 * i, (i % 300) as u16, 7, i % 2 == 0, 1, 2)).collect();
        let whole = dir.path().join("whole.csv");
        write_labels(&whole, &rows).unwrap();
        let piecewise = dir.path().join("piecewise.csv");
        let n = write_labels_while(&piecewise, |sink| -> Result<usize, CsvError> {
            for piece in rows.chunks(700) {
                assert!(sink.push(piece).is_continue());
            }
            Ok(sink.rows_written())
        })
        .unwrap();
        assert_eq!(n, rows.len());
        assert!(std::fs::read(&piecewise).unwrap() == std::fs::read(&whole).unwrap());
        // a failing producer: its error, and no file (nor a temporary one) left
        let failed = dir.path().join("failed.csv");
        let r = write_labels_while(&failed, |sink| -> Result<(), CsvError> {
            let _ = sink.push(&rows[..10]);
            Err(CsvError::Empty { file: "producer".into(), expected: "its own error" })
        });
        assert!(matches!(r, Err(CsvError::Empty { expected: "its own error", .. })), "{r:?}");
        let mut names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        names.sort();
        assert_eq!(names, ["piecewise.csv", "whole.csv"]);
        // a directory that is not there: the write error, naming the file
        let nowhere = dir.path().join("missing").join("labels.csv");
        let r = write_labels_while(&nowhere, |sink| -> Result<(), CsvError> {
            let _ = sink.push(&rows[..10]);
            Ok(())
        });
        assert!(matches!(&r, Err(CsvError::Io { file, .. }) if file == &nowhere), "{r:?}");
    }

    /// By direct I/O (where the temporary directory's file system allows it) and through the
    /// page cache: the same bytes as written at once, for files of no row, of one, of several
    /// chunks with a partial last block, and long enough for the page-cache path's syncs while the
    /// rows are produced (several of them, signalled while others run); a failing producer leaves
    /// no file either way.
    #[test]
    fn direct_and_cached_writes_give_the_same_bytes() {
        let dir = tempfile::tempdir().unwrap();
        let probe = dir.path().join("probe");
        std::fs::write(&probe, b"").unwrap();
        if direct::Direct::open(&probe, File::open(&probe).unwrap()).is_none() {
            eprintln!("note: {} refuses direct I/O; only the page-cache path is tested", dir.path().display());
        }
        std::fs::remove_file(&probe).unwrap();
        for n in [0usize, 1, 50_000, 123_457, 3 * WRITE_BEHIND_ROWS + 12_345] {
            let rows: Vec<LabelRow> = (0..n)
                .map(|i| {
                    row(
                        5_000_000 + 7 * i as i64,
                        (i % 346) as u16,
                        (i % 260) as u16,
                        i % 5 == 0,
                        (i / 997) as u32,
                        (i % 3) as u32,
                    )
                })
                .collect();
            let mut want = Vec::new();
            write_labels_to(&mut want, &rows).unwrap();
            for allow_direct in [true, false] {
                let path = dir.path().join(format!("labels_{n}_{allow_direct}.csv"));
                let (pushed, staged) = stage_labels_with(
                    &path,
                    |sink| -> Result<usize, CsvError> {
                        // (pieces, then the rest as runs)
                        let half = n / 2;
                        for piece in rows[..half].chunks(9_999) {
                            assert!(sink.push(piece).is_continue());
                        }
                        assert!(sink.push_runs(rows[half..].chunks(7_777)).is_continue());
                        Ok(sink.rows_written())
                    },
                    allow_direct,
                )
                .unwrap();
                staged.commit().unwrap();
                assert_eq!(pushed, n);
                let got = std::fs::read(&path).unwrap();
                assert!(
                    got == want,
                    "{n} rows, direct allowed {allow_direct}: {} bytes, want {}",
                    got.len(),
                    want.len()
                );
                assert_eq!(read_labels(&path).unwrap().len(), n);
                // a producer that fails after some chunks: its error, no file
                let failed = dir.path().join(format!("failed_{n}_{allow_direct}.csv"));
                let r = stage_labels_with(
                    &failed,
                    |sink| -> Result<(), CsvError> {
                        let _ = sink.push(&rows);
                        Err(CsvError::Empty { file: "producer".into(), expected: "its own error" })
                    },
                    allow_direct,
                );
                assert!(matches!(r, Err(CsvError::Empty { .. })), "{r:?}");
                assert!(!failed.exists());
            }
        }
        let mut names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
        names.retain(|n| n.to_string_lossy().starts_with('.'));
        assert!(names.is_empty(), "temporary files left: {names:?}");
    }

    fn row(t_us: i64, x: u16, y: u16, p: bool, frame: u32, label: u32) -> LabelRow {
        LabelRow { t_us, x, y, p, frame, label }
    }

    #[test]
    fn writes_exact_text_and_reads_it_back() {
        let rows = vec![row(-5, 0, 259, true, 0, 0), row(i64::MAX, 345, 1, false, 4_000_000_000, 17)];
        let mut out = Vec::new();
        write_labels_to(&mut out, &rows).unwrap();
        let text = String::from_utf8(out.clone()).unwrap();
        assert_eq!(text, format!("t_us,x,y,p,frame,label\n-5,0,259,1,0,0\n{},345,1,0,4000000000,17\n", i64::MAX));
        assert_eq!(read_labels_from(&out[..]).unwrap(), rows);
        let min = vec![row(i64::MIN, 1, 1, true, 1, 1)];
        let mut out = Vec::new();
        write_labels_to(&mut out, &min).unwrap();
        assert_eq!(read_labels_from(&out[..]).unwrap(), min);
    }

    #[test]
    fn accepts_extra_columns_crlf_and_no_final_newline() {
        let text = "t_us,x,y,p,frame,label,score\r\n10,1,2,1,0,3,0.5\r\n\r\n11,2,3,0,1,0,0.1";
        let rows = read_labels_from(text.as_bytes()).unwrap();
        assert_eq!(rows, vec![row(10, 1, 2, true, 0, 3), row(11, 2, 3, false, 1, 0)]);
    }

    #[test]
    fn errors_name_file_line_column_and_expectation() {
        let e = read_labels_from("t,x,y,p,frame,label\n".as_bytes()).unwrap_err();
        assert!(matches!(e, CsvError::Header { .. }), "{e}");
        assert!(e.to_string().contains("expected `t_us,x,y,p,frame,label`"), "{e}");
        let e = read_labels_from("".as_bytes()).unwrap_err();
        assert!(matches!(e, CsvError::Empty { .. }));
        let e = read_labels_from("t_us,x,y,p,frame,label\n1,2,3,1,0,0\n2,2,3,-1,0,0\n".as_bytes()).unwrap_err();
        match &e {
            CsvError::Field { line, column, name, found, .. } => {
                assert_eq!((*line, *column, *name, found.as_str()), (3, 4, "p", "-1"));
            }
            other => panic!("wrong error {other}"),
        }
        let e = e.with_file(Path::new("/tmp/gt.csv"));
        let msg = e.to_string();
        assert!(msg.contains("/tmp/gt.csv") && msg.contains("line 3, column 4") && msg.contains("1 (ON) or 0 (OFF)"));
        let e = read_labels_from("t_us,x,y,p,frame,label\n1,2,3\n".as_bytes()).unwrap_err();
        assert!(matches!(e, CsvError::Columns { line: 2, found: 3, expected: 6, .. }), "{e}");
        let e = read_labels_from("t_us,x,y,p,frame,label\n1,70000,3,1,0,0\n".as_bytes()).unwrap_err();
        assert!(matches!(e, CsvError::Field { column: 2, .. }), "{e}");
        let e = read_labels_from("t_us,x,y,p,frame,label\n1.5,1,3,1,0,0\n".as_bytes()).unwrap_err();
        assert!(matches!(e, CsvError::Field { column: 1, .. }), "{e}");
        let e = read_labels_from("t_us,x,y,p,frame,label\n1,1,3,1,0,x\n".as_bytes()).unwrap_err();
        assert!(matches!(e, CsvError::Field { column: 6, .. }), "{e}");
    }

    #[test]
    fn a_binary_file_is_named_not_text_and_shown_by_a_short_escaped_prefix() {
        // the start of a MAT v7.3 file: text, padding, then the HDF5 signature and NUL bytes
        let mut mat = b"MATLAB 7.3 MAT-file, Platform: evtrack-io, Created by: evtrack".to_vec();
        mat.extend_from_slice(&[b' '; 60]);
        mat.extend_from_slice(b"\x00\x02IM\x89HDF\r\n\x1a\n");
        let e = read_labels_from(&mat[..]).unwrap_err().with_file(Path::new("sim.mat"));
        assert!(matches!(e, CsvError::NotText { reason: "holds a NUL byte", .. }), "{e}");
        assert_eq!(
            e.to_string(),
            "sim.mat: not a text CSV file: its first line holds a NUL byte (it starts `MATLAB 7.3 MAT-file, \
             Platform: evtrack-i...`); expected a CSV file whose first line is the header `t_us,x,y,p,frame,label`"
        );
        // a PNG (no line end for a while, bytes that are not UTF-8) and no NUL byte before its first line end
        let e = read_tracks_like(b"\x89PNG\r\n\x1a\n");
        assert!(matches!(&e, CsvError::NotText { reason: "is not UTF-8", start, .. } if start == "\\x89PNG"), "{e}");
        // a text header that is wrong: its start only, escaped
        let long = format!("t,x,y\tp,{}\u{1b}[31m\n", "c".repeat(100));
        let e = read_labels_from(long.as_bytes()).unwrap_err();
        match &e {
            CsvError::Header { found, .. } => assert_eq!(found, &format!("t,x,y\\tp,{}...", "c".repeat(32))),
            other => panic!("wrong error {other}"),
        }
        assert_eq!(preview("a\u{1b}b\0\u{e9}".as_bytes()), "a\\u{1b}b\\0\u{e9}");
        assert_eq!(preview(b"ab\xffc"), "ab\\xffc");
        assert_eq!(preview(&[b'x'; 41]), format!("{}...", "x".repeat(40)));
        assert_eq!(preview(&[b'x'; 40]), "x".repeat(40));
        // a field's text is shown the same way
        let e = read_labels_from("t_us,x,y,p,frame,label\n1,2,3,1,0,\x01\x02\n".as_bytes()).unwrap_err();
        assert!(matches!(&e, CsvError::Field { found, .. } if found == "\\u{1}\\u{2}"), "{e}");
        // a binary file without a line end for more than the header's limit is judged on its start
        let zeros = vec![0u8; (MAX_HEADER_BYTES as usize) * 3];
        assert!(matches!(read_labels_from(&zeros[..]), Err(CsvError::NotText { .. })));
        // a header longer than the limit (many extra columns) is read whole
        let mut wide = String::from(LABELS_HEADER);
        while wide.len() <= MAX_HEADER_BYTES as usize {
            wide.push_str(",extra");
        }
        let text = format!("{wide}\n1,2,3,1,0,7\n");
        assert_eq!(read_labels_from(text.as_bytes()).unwrap(), vec![row(1, 2, 3, true, 0, 7)]);
    }

    fn read_tracks_like(bytes: &[u8]) -> CsvError {
        crate::tracks::read_tracks_from(bytes).unwrap_err()
    }

    #[test]
    fn rows_that_are_not_the_events_are_named_by_line() {
        use evtrack_core::Event;
        let events = [Event::new(5, 1, 2, true), Event::new(7, 3, 4, false)];
        let rows = [row(5, 1, 2, true, 0, 1), row(7, 3, 9, false, 0, 1)];
        let f = Path::new("l.csv");
        check_label_rows(&rows, &events, f).unwrap_err();
        let e = check_label_rows(&rows, &events, f).unwrap_err().to_string();
        assert!(
            e.starts_with(
                "l.csv: line 3 (counting the header as line 1) is the event t_us=7 x=3 y=9 p=0, but the recording's \
                 event for that line is t_us=7 x=3 y=4 p=0"
            ),
            "{e}"
        );
        let e = check_label_rows(&rows[..1], &events, f).unwrap_err().to_string();
        assert!(e.contains("l.csv: 1 data rows, but the recording has 2 events"), "{e}");
        check_label_rows(&rows[..1], &events[..1], f).unwrap();
    }

    #[test]
    fn file_round_trip_and_missing_file_error() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("labels.csv");
        let rows: Vec<_> = (0..1000)
            .map(|i| row(i * 7, (i % 346) as u16, (i % 260) as u16, i % 3 == 0, (i / 100) as u32, (i % 4) as u32))
            .collect();
        write_labels(&p, &rows).unwrap();
        assert_eq!(read_labels(&p).unwrap(), rows);
        let e = read_labels(&dir.path().join("nope.csv")).unwrap_err();
        assert!(e.to_string().contains("nope.csv"), "{e}");
    }

    #[test]
    fn integer_parsing_matches_std() {
        for v in [0i64, 1, 9, 10, 99, 100, 12345678901234, -1, -10, i64::MIN, i64::MAX] {
            assert_eq!(parse_i64(v.to_string().as_bytes()), Some(v));
        }
        assert_eq!(parse_u64(b"18446744073709551616", u64::MAX), None);
        assert_eq!(parse_i64(b"9223372036854775808"), None);
    }
}
