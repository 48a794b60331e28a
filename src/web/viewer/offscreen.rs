//! Draft frames drawn off screen at a lower resolution, then stretched over the drawing
//! buffer.

use three_d::{Context, DepthTexture2D, Interpolation, ScissorBox, Texture2D, Wrapping};

/// Where a draft frame is drawn before it is stretched over the drawing buffer: colour
/// (sampled linearly when stretched) and depth, at the draft resolution. Kept from one
/// draft to the next (made again only when the size changes).
pub(super) struct Offscreen {
    pub(super) color: Texture2D,
    pub(super) depth: DepthTexture2D,
}

impl Offscreen {
    pub(super) fn new(context: &Context, width: u32, height: u32) -> Offscreen {
        let (linear, clamp) = (Interpolation::Linear, Wrapping::ClampToEdge);
        Offscreen {
            color: Texture2D::new_empty::<[u8; 4]>(context, width, height, linear, linear, None, clamp, clamp),
            depth: DepthTexture2D::new::<f32>(context, width, height, clamp, clamp),
        }
    }

    pub(super) fn size(&self) -> (u32, u32) {
        (self.color.width(), self.color.height())
    }
}

/// Stretches the colour of `framebuffer` (`from` pixels) over the drawing buffer (`to`
/// pixels), filtered linearly, and deletes the framebuffer. The drawing buffer must not be
/// multisampled.
pub(super) fn blit_to_screen(
    context: &Context,
    framebuffer: three_d::context::Framebuffer,
    from: (u32, u32),
    to: (u32, u32),
) {
    use three_d::context::{HasContext, COLOR_BUFFER_BIT, DRAW_FRAMEBUFFER, FRAMEBUFFER, LINEAR, READ_FRAMEBUFFER};
    // A blit is clipped by the scissor box, which three-d left at the draft's size.
    context.set_scissor(ScissorBox::new_at_origo(to.0, to.1));
    let [fw, fh, tw, th] = [from.0, from.1, to.0, to.1].map(|n| i32::try_from(n).unwrap_or(i32::MAX));
    // SAFETY: glow marks every GL call unsafe; on WebGL2 the browser validates each one.
    // `framebuffer` is live: three-d made it for this frame and handed it over.
    unsafe {
        context.bind_framebuffer(READ_FRAMEBUFFER, Some(framebuffer));
        context.bind_framebuffer(DRAW_FRAMEBUFFER, None);
        context.blit_framebuffer(0, 0, fw, fh, 0, 0, tw, th, COLOR_BUFFER_BIT, LINEAR);
        context.bind_framebuffer(FRAMEBUFFER, None);
    }
    delete_framebuffer(context, framebuffer);
}

pub(super) fn delete_framebuffer(context: &Context, framebuffer: three_d::context::Framebuffer) {
    use three_d::context::HasContext;
    // SAFETY: as in `blit_to_screen`; the framebuffer is not used after this.
    unsafe { context.delete_framebuffer(framebuffer) }
}
