//! Text and keys drawn over the viewport image: the stable planes' labels at their patches and
//! the approach arrows' colour legend.
//!
//! In: the viewport's rect, its camera, the labels the draw list came with, the app state. Out:
//! egui shapes over the image.

use super::state::App;
use nalgebra::Point3;
use semgrasp_render::Camera;
use semgrasp_view::PlaneLabel;

/// Writes each label at its point's projection (those behind the camera or outside, and those
/// `hidden` says the object hides, are left out); where two would overlap, the more probable
/// plane's is written (the plane stood on first).
pub fn labels(
    ui: &egui::Ui,
    rect: egui::Rect,
    camera: &Camera,
    labels: &[PlaneLabel],
    hidden: impl Fn(&Point3<f32>) -> bool,
) {
    let painter = ui.painter().with_clip_rect(rect);
    let (w, h) = (rect.width().max(1.0) as u32, rect.height().max(1.0) as u32);
    let mut order: Vec<&PlaneLabel> = labels.iter().collect();
    order.sort_by(|a, b| b.probability.total_cmp(&a.probability).then(a.index.cmp(&b.index)));
    let mut taken: Vec<egui::Rect> = Vec::new();
    for l in order {
        if hidden(&Point3::from(l.at)) {
            continue;
        }
        let Some((px, _)) = camera.project(&Point3::from(l.at), w, h) else { continue };
        let at = egui::pos2(rect.min.x + px[0], rect.min.y + px[1]);
        let font = egui::FontId::proportional(12.0);
        let colour = egui::Color32::from_rgb(20, 50, 120);
        let galley = painter.layout_no_wrap(l.text.clone(), font, colour);
        let r = egui::Rect::from_center_size(at, galley.size()).expand(2.0);
        if !rect.contains_rect(r) || taken.iter().any(|t| t.intersects(r)) {
            continue;
        }
        taken.push(r);
        painter.rect_filled(r, 3.0, egui::Color32::from_rgba_unmultiplied(255, 255, 255, 210));
        painter.galley(r.min + egui::vec2(2.0, 2.0), galley, colour);
    }
}

/// The approach arrows' key in the viewport's lower left: what they are and the colour scale.
pub fn legend(ui: &egui::Ui, rect: egui::Rect, app: &App) {
    let Some((text, colours)) = super::viewport::legend(app) else { return };
    let painter = ui.painter().with_clip_rect(rect);
    let font = egui::FontId::proportional(12.0);
    let galley = painter.layout_no_wrap(text, font, egui::Color32::from_gray(30));
    let (swatch, gap) = (egui::vec2(14.0, 10.0), 6.0);
    let width = galley.size().x.max(swatch.x * colours.len() as f32) + 12.0;
    let height = galley.size().y + swatch.y + gap + 12.0;
    let panel = egui::Rect::from_min_size(
        rect.left_bottom() + egui::vec2(8.0, -8.0 - height),
        egui::vec2(width, height),
    );
    painter.rect_filled(panel, 4.0, egui::Color32::from_rgba_unmultiplied(255, 255, 255, 220));
    painter.galley(panel.min + egui::vec2(6.0, 6.0), galley.clone(), egui::Color32::from_gray(30));
    let y = panel.min.y + 6.0 + galley.size().y + gap;
    for (k, c) in colours.iter().enumerate() {
        let min = egui::pos2(panel.min.x + 6.0 + swatch.x * k as f32, y);
        painter.rect_filled(
            egui::Rect::from_min_size(min, swatch),
            0.0,
            egui::Color32::from_rgb(c[0], c[1], c[2]),
        );
    }
}
