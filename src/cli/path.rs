//! `twopass render --camera-path`: every frame of a camera path from one
//! solution and one postprocess (the paper's "bake once, render many
//! views"), written one file a frame through a printf-style pattern, with a
//! bar over the frames and the seconds a frame takes. Its own file because
//! the frame loop, the output pattern and its summary are apart from the
//! single render's.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use twopass::render::postprocess::Postprocess;
use twopass::scene::camera::CameraPath;
use twopass::scene::settings::RenderSettings;

use super::Clock;
use crate::RenderArgs;

/// An output name with at most one frame-number placeholder, `%d` or
/// `%0Nd` (N digits, zero-padded); `%%` is a literal `%`.
#[derive(Debug, Clone, PartialEq)]
pub struct FramePattern {
    prefix: String,
    /// `Some(digits)` where the placeholder is (0: as many as needed).
    placeholder: Option<usize>,
    suffix: String,
}

impl FramePattern {
    /// Parses `pattern` for a path of `frames` frames: a pattern without a
    /// placeholder names one file, so it is refused for more than one
    /// frame; the extension must be an image format's.
    pub fn parse(pattern: &Path, frames: usize) -> Result<FramePattern> {
        let Some(text) = pattern.to_str() else {
            bail!("{}: the output pattern is not UTF-8", pattern.display());
        };
        let bad = |m: &str| -> Result<FramePattern> {
            bail!("output pattern `{text}`: {m} (use %d or %0Nd, e.g. frames/%04d.png; %% is a literal %)")
        };
        let mut out = FramePattern {
            prefix: String::new(),
            placeholder: None,
            suffix: String::new(),
        };
        let mut chars = text.chars().peekable();
        while let Some(c) = chars.next() {
            if c != '%' {
                match out.placeholder {
                    None => out.prefix.push(c),
                    Some(_) => out.suffix.push(c),
                }
                continue;
            }
            let mut digits = String::new();
            while let Some(&d) = chars.peek().filter(|d| d.is_ascii_digit()) {
                digits.push(d);
                chars.next();
            }
            match chars.next() {
                Some('%') if digits.is_empty() => match out.placeholder {
                    None => out.prefix.push('%'),
                    Some(_) => out.suffix.push('%'),
                },
                Some('d') => {
                    if out.placeholder.is_some() {
                        return bad("more than one frame-number placeholder");
                    }
                    let width = if digits.is_empty() {
                        0
                    } else if digits.starts_with('0') && digits.len() >= 2 && digits.len() <= 3 {
                        digits[1..].parse::<usize>().unwrap_or(0)
                    } else {
                        return bad(&format!(
                            "%{digits}d: give the width as %0Nd, N from 1 to 20"
                        ));
                    };
                    if !digits.is_empty() && !(1..=20).contains(&width) {
                        return bad(&format!("%{digits}d: the width must be 1 to 20"));
                    }
                    out.placeholder = Some(width);
                }
                _ => return bad("a % that is not %d, %0Nd or %%"),
            }
        }
        if out.placeholder.is_none() && frames > 1 {
            bail!(
                "output `{text}` names one file, but the camera path has {frames} frames: put the frame number in it, e.g. frames/%04d.png"
            );
        }
        twopass::base::image::Format::from_path(&out.path(0))?;
        Ok(out)
    }

    /// The file of frame `k`.
    pub fn path(&self, k: usize) -> PathBuf {
        let number = match self.placeholder {
            None => String::new(),
            Some(w) => format!("{k:0w$}"),
        };
        PathBuf::from(format!("{}{number}{}", self.prefix, self.suffix))
    }
}

/// A camera path to render and where its frames go, checked before any
/// work (the preprocess, or loading the solution) starts.
pub struct Frames {
    path: CameraPath,
    pattern: FramePattern,
    output: PathBuf,
}

impl Frames {
    /// The `--camera-path` of `a` (none without one), every frame resized
    /// by `--width`/`--height` and validated, and the output pattern
    /// (default `<stem>-%04d.png`).
    pub fn prepare(a: &RenderArgs, stem: &str) -> Result<Option<Frames>> {
        let Some(file) = &a.camera_path else {
            return Ok(None);
        };
        let mut path = CameraPath::load(file)?;
        path.resize(a.width, a.height);
        for (k, c) in path.cameras().iter().enumerate() {
            c.validate(&twopass::base::error::Location::file(file))
                .with_context(|| format!("frame {k} at the size of --width/--height"))?;
        }
        let output = a
            .output
            .clone()
            .unwrap_or_else(|| PathBuf::from(format!("{stem}-%04d.png")));
        let pattern = FramePattern::parse(&output, path.len())?;
        Ok(Some(Frames {
            path,
            pattern,
            output,
        }))
    }

    /// Renders every frame with `post` and prints the summary: frames,
    /// the seconds a frame (render and write), the setup before them.
    pub fn render(
        &self,
        post: &Postprocess,
        diffuse_only: bool,
        settings: &RenderSettings,
        quiet: bool,
        clock: &Clock,
    ) -> Result<()> {
        let t_setup = clock.t0.elapsed().as_secs_f64();
        let r = render_frames(
            post,
            &self.path,
            &self.pattern,
            diffuse_only,
            settings.exposure,
            quiet,
        )?;
        if !quiet {
            let c = &self.path.cameras()[0];
            let n = r.frames as f64;
            eprintln!(
                "{}: {} frames of {}x{}{}; load {:.2} s, setup {:.2} s; {:.4} s a frame (render {:.4} s, write {:.4} s); total {:.2} s, peak memory {}",
                self.output.display(),
                r.frames,
                c.width,
                c.height,
                if diffuse_only { ", diffuse only" } else { "" },
                clock.load,
                t_setup - clock.load,
                (r.render_seconds + r.write_seconds) / n,
                r.render_seconds / n,
                r.write_seconds / n,
                clock.t0.elapsed().as_secs_f64(),
                super::peak_memory()
            );
        }
        Ok(())
    }
}

/// What a path's frames took.
struct PathReport {
    frames: usize,
    render_seconds: f64,
    write_seconds: f64,
}

/// Renders every frame of `path` with `post` (full, or diffuse-only) to
/// the files of `pattern`, each written atomically, the folders made as
/// needed; a bar over the frames shows the mean seconds a frame.
fn render_frames(
    post: &Postprocess,
    path: &CameraPath,
    pattern: &FramePattern,
    diffuse_only: bool,
    exposure: f32,
    quiet: bool,
) -> Result<PathReport> {
    let bar = (!quiet).then(|| {
        let bar =
            ProgressBar::with_draw_target(Some(path.len() as u64), ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template(
                "{msg:>14} [{bar:40}] {pos}/{len} frames, {prefix} {elapsed_precise} eta {eta}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        bar.set_message(if diffuse_only {
            "diffuse frames"
        } else {
            "frames"
        });
        bar
    });
    let (mut render_seconds, mut write_seconds) = (0.0, 0.0);
    let t0 = Instant::now();
    for (k, camera) in path.cameras().iter().enumerate() {
        let out = pattern.path(k);
        let t = Instant::now();
        let image = if diffuse_only {
            post.render_diffuse(camera)?
        } else {
            post.render(camera, &twopass::base::progress::Silent)?.0
        };
        render_seconds += t.elapsed().as_secs_f64();
        let t = Instant::now();
        if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create the folder {}", dir.display()))?;
        }
        image
            .write(&out, exposure)
            .with_context(|| format!("cannot write frame {k} to {}", out.display()))?;
        write_seconds += t.elapsed().as_secs_f64();
        if let Some(b) = &bar {
            b.set_prefix(format!(
                "{:.3} s/frame",
                t0.elapsed().as_secs_f64() / (k + 1) as f64
            ));
            b.inc(1);
        }
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    Ok(PathReport {
        frames: path.len(),
        render_seconds,
        write_seconds,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(p: &str, frames: usize) -> Result<Vec<String>> {
        let f = FramePattern::parse(Path::new(p), frames)?;
        Ok([0, 7, 12345]
            .iter()
            .map(|&k| f.path(k).display().to_string())
            .collect())
    }

    #[test]
    fn patterns_number_the_frames_like_printf() {
        assert_eq!(
            names("frames/%04d.png", 60).unwrap(),
            ["frames/0000.png", "frames/0007.png", "frames/12345.png"]
        );
        assert_eq!(
            names("f%d.exr", 2).unwrap(),
            ["f0.exr", "f7.exr", "f12345.exr"]
        );
        assert_eq!(
            names("100%%-%02d.pfm", 2).unwrap(),
            ["100%-00.pfm", "100%-07.pfm", "100%-12345.pfm"]
        );
        assert_eq!(names("one.png", 1).unwrap(), ["one.png"; 3]);
    }

    #[test]
    fn bad_patterns_are_refused_with_the_reason() {
        for (p, frames, why) in [
            ("one.png", 2, "names one file"),
            ("%d-%d.png", 2, "more than one"),
            ("%4d.png", 2, "%0Nd"),
            ("%s.png", 2, "not %d"),
            ("f%", 2, "not %d"),
            ("%04d.jpg", 2, "unknown image format"),
        ] {
            let e = format!("{:#}", names(p, frames).unwrap_err());
            assert!(e.contains(why), "{p}: {e}");
        }
    }
}
