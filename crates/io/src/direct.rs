//! A file written by direct I/O (`O_DIRECT`) from threads of its own: the writer hands over
//! full chunks of block-aligned memory with their offsets, two threads write them (two writes
//! in flight), and the device reads them from that memory. Nothing is copied into the page
//! cache, whose per-page work (the copy, the delayed allocation, the accounting) took as much
//! CPU as formatting `labels.csv` itself; the threads only wait on the device. The last chunk
//! is padded with zeros to the block size and the file cut back to its length.
//!
//! Linux only. Where the file system refuses direct I/O (tmpfs, some network and FUSE file
//! systems), or on other systems, [`Direct::open`] gives `None` and the caller writes through
//! the page cache as usual.

use std::fs::File;
use std::io;
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, SyncSender};
use std::thread::{Scope, ScopedJoinHandle};

/// Alignment of the chunks in memory, of their lengths and of their offsets in the file: a
/// multiple of every Linux block device's logical block size (512 or 4096 bytes).
pub(crate) const ALIGN: usize = 4096;

/// Chunks in flight at most (written, waiting, or being filled), so at most this many buffers.
const BUFFERS: usize = 8;

/// Writing threads: two writes in flight keep the device busier than one (136 MB in 0.22-0.28 s
/// against 0.27-0.43 s here).
const WRITERS: usize = 2;

/// A zeroed buffer that holds `len` bytes from [`start`] on (an [`ALIGN`]-aligned address).
pub(crate) fn aligned_buffer(len: usize) -> Vec<u8> {
    vec![0u8; len + ALIGN]
}

/// Where in `buf` (from [`aligned_buffer`]) the aligned bytes start.
pub(crate) fn start(buf: &[u8]) -> usize {
    (ALIGN - buf.as_ptr() as usize % ALIGN) % ALIGN
}

/// A file open for direct I/O, the same file open as usual (for the writes direct I/O refuses
/// after all), the first error of the writes, and the writing threads' queue.
pub(crate) struct Direct {
    file: File,
    plain: File,
    error: Mutex<Option<io::Error>>,
    /// The chunks to write, taken by whichever writing thread is free ([`Direct::start`]).
    queue: Mutex<Option<Receiver<Chunk>>>,
    /// Set once a write that direct I/O refused although the probe passed has gone through the
    /// page cache instead: every later one goes there too.
    refused: AtomicBool,
}

/// A chunk to write: its buffer, where the bytes start in it, how many, and the file offset.
type Chunk = (Vec<u8>, usize, usize, u64);

impl Direct {
    /// The existing file `path` (being written, empty; `plain` is it, open as usual) opened a
    /// second time, for direct I/O, once a probe write of one zero block at its start has worked
    /// (it is overwritten or cut off later); `None` where direct I/O is refused.
    pub(crate) fn open(path: &Path, plain: File) -> Option<Self> {
        #[cfg(target_os = "linux")]
        {
            use std::os::unix::fs::{FileExt, OpenOptionsExt};
            let file = std::fs::OpenOptions::new().write(true).custom_flags(libc::O_DIRECT).open(path).ok()?;
            let probe = aligned_buffer(ALIGN);
            let s = start(&probe);
            file.write_all_at(&probe[s..s + ALIGN], 0).ok()?;
            Some(Self {
                file,
                plain,
                error: Mutex::new(None),
                queue: Mutex::new(None),
                refused: AtomicBool::new(false),
            })
        }
        #[cfg(not(target_os = "linux"))]
        {
            let _ = (path, plain);
            None
        }
    }

    /// The first write error so far, as a new error of the same kind and message.
    fn failed(&self) -> Option<io::Error> {
        let e = self.error.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        e.as_ref().map(|e| io::Error::new(e.kind(), e.to_string()))
    }

    /// Starts the writing threads in `scope`; chunks go to them through the [`Chunks`].
    pub(crate) fn start<'s>(&'s self, scope: &'s Scope<'s, '_>) -> Chunks<'s> {
        let (tx, rx) = std::sync::mpsc::sync_channel::<Chunk>(BUFFERS);
        *self.queue.lock().unwrap_or_else(std::sync::PoisonError::into_inner) = Some(rx);
        let (back, pool) = std::sync::mpsc::channel::<Vec<u8>>();
        let (queue, refused) = (&self.queue, &self.refused);
        let threads = (0..WRITERS)
            .map(|_| {
                let back = back.clone();
                scope.spawn(move || {
                    loop {
                        // (one thread waits for the next chunk while the other writes)
                        let next = match &*queue.lock().unwrap_or_else(std::sync::PoisonError::into_inner) {
                            Some(rx) => rx.recv(),
                            None => break,
                        };
                        let Ok((buf, at, len, offset)) = next else { break };
                        let bytes = &buf[at..at + len];
                        let file = if refused.load(Ordering::Relaxed) { &self.plain } else { &self.file };
                        let r = match write_at(file, bytes, offset) {
                            Err(e) if e.kind() == io::ErrorKind::InvalidInput && std::ptr::eq(file, &self.file) => {
                                refused.store(true, Ordering::Relaxed);
                                write_at(&self.plain, bytes, offset)
                            }
                            r => r,
                        };
                        if let Err(e) = r {
                            // (the first error ends the writing: the writer's next send sees it)
                            self.error.lock().unwrap_or_else(std::sync::PoisonError::into_inner).get_or_insert(e);
                            break;
                        }
                        let _ = back.send(buf);
                    }
                })
            })
            .collect();
        Chunks { direct: self, tx: Some(tx), pool, made: 0, offset: 0, threads }
    }
}

#[cfg(target_os = "linux")]
fn write_at(file: &File, bytes: &[u8], offset: u64) -> io::Result<()> {
    use std::os::unix::fs::FileExt;
    file.write_all_at(bytes, offset)
}

#[cfg(not(target_os = "linux"))]
fn write_at(_: &File, _: &[u8], _: u64) -> io::Result<()> {
    Err(io::Error::other("direct I/O is for Linux only"))
}

/// The writer's end of [`Direct::start`]: chunks handed over in file order (each with its
/// offset: the threads may finish them in any order).
pub(crate) struct Chunks<'s> {
    direct: &'s Direct,
    tx: Option<SyncSender<Chunk>>,
    pool: Receiver<Vec<u8>>,
    /// Buffers made so far (at most [`BUFFERS`]; then the threads' are reused).
    made: usize,
    /// File length handed over so far.
    offset: u64,
    threads: Vec<ScopedJoinHandle<'s, ()>>,
}

impl Chunks<'_> {
    /// Hands over `buf[at..at + len]` (`at` from [`start`], `len` a multiple of [`ALIGN`]) and
    /// puts an empty buffer of the same size in its place (waiting for one when [`BUFFERS`] are
    /// in flight). Fails with the first error of the writes so far.
    pub(crate) fn send(&mut self, buf: &mut Vec<u8>, at: usize, len: usize) -> io::Result<()> {
        debug_assert!(len.is_multiple_of(ALIGN) && (buf.as_ptr() as usize + at).is_multiple_of(ALIGN));
        if let Some(e) = self.direct.failed() {
            return Err(e);
        }
        let fresh = if self.made < BUFFERS {
            self.made += 1;
            aligned_buffer(buf.len() - ALIGN)
        } else {
            self.pool.recv().map_err(|_| self.lost())?
        };
        let full = std::mem::replace(buf, fresh);
        self.tx.as_ref().ok_or_else(|| self.lost())?.send((full, at, len, self.offset)).map_err(|_| self.lost())?;
        self.offset += len as u64;
        Ok(())
    }

    /// The error of writing threads that are gone (they failed, or panicked).
    fn lost(&self) -> io::Error {
        self.direct.failed().unwrap_or_else(|| io::Error::other("the direct-I/O writing threads stopped"))
    }

    /// Hands over the last bytes `buf[at..at + len]` (any `len`; the buffer must hold them
    /// padded to [`ALIGN`]), waits for every write, and cuts the file to its length. Fails with
    /// the first error of the writes.
    pub(crate) fn finish(mut self, mut buf: Vec<u8>, at: usize, len: usize) -> io::Result<()> {
        let padded = len.next_multiple_of(ALIGN);
        if padded > 0 {
            buf[at + len..at + padded].fill(0);
            self.send(&mut buf, at, padded)?;
        }
        drop(self.tx.take());
        for t in std::mem::take(&mut self.threads) {
            if t.join().is_err() {
                return Err(self.lost());
            }
        }
        if let Some(e) = self.direct.failed() {
            return Err(e);
        }
        self.direct.file.set_len(self.offset - (padded - len) as u64)
    }
}
