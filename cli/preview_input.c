/* preview_input.c - the preview's keys and mouse. Every key, typed in the
 * window or pressed by a script (--keys), becomes a cli_preview_cmd (cli.h)
 * that pv_command carries out on the view; dragging orbits (left button)
 * or pans (shift-left, right or middle button) the camera, the wheel zooms.
 * Each change asks the render thread for the new view at once.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

#if defined(UVT_WITH_GLFW) && UVT_WITH_GLFW

#include <math.h>

#include "preview_internal.h"

/* Rodrigues' rotation of v about the unit axis k by angle a (radians):
 * v cos a + (k x v) sin a + k (k . v)(1 - cos a).
 * <1 0 0> about <0 1 0> by pi/2 -> <0 0 -1>. */
static uvt_vec3 pv_rotate(uvt_vec3 v, uvt_vec3 k, double a)
{
    uvt_real c = (uvt_real)cos(a), s = (uvt_real)sin(a);
    return uvt_v3_add(uvt_v3_add(uvt_v3_scale(v, c), uvt_v3_scale(uvt_v3_cross(k, v), s)),
                      uvt_v3_scale(k, uvt_v3_dot(k, v) * (1 - c)));
}

/* Orbit the eye about look_at: yaw radians about the camera's up axis, then
 * pitch radians about its right axis, keeping the eye between 1 degree of
 * either pole of the up axis. Positive yaw moves the eye to the right of the
 * view, positive pitch moves it down. */
static void pv_orbit(uvt_camera *cam, double yaw, double pitch)
{
    uvt_vec3 up = uvt_v3_normalize(cam->up);
    uvt_vec3 o = uvt_v3_sub(cam->eye, cam->look_at);
    uvt_vec3 r;
    double len = (double)uvt_v3_length(o), polar, lim = 3.14159265358979323846 / 180.0;
    if (!(len > 0) || uvt_v3_is_zero(up)) return;
    o = pv_rotate(o, up, -yaw);
    polar = acos(fmax(-1.0, fmin(1.0, (double)uvt_v3_dot(o, up) / len)));
    if (polar + pitch > 3.14159265358979323846 - lim) pitch = 3.14159265358979323846 - lim - polar;
    if (polar + pitch < lim) pitch = lim - polar;
    r = uvt_v3_cross(uvt_v3_neg(o), up); /* w x up, w the view direction */
    if (uvt_v3_length(r) > 0) o = pv_rotate(o, uvt_v3_normalize(r), -pitch);
    cam->eye = uvt_v3_add(cam->look_at, o);
}

/* Pan by (dx, dy) window units, of a window `height` units high: the point
 * at look_at's depth follows the pointer. */
static void pv_pan(uvt_camera *cam, double dx, double dy, double height)
{
    uvt_vec3 o = uvt_v3_sub(cam->eye, cam->look_at);
    uvt_vec3 w = uvt_v3_normalize(uvt_v3_neg(o));
    uvt_vec3 r = uvt_v3_normalize(uvt_v3_cross(w, cam->up));
    uvt_vec3 s = uvt_v3_cross(r, w);
    double per = 2.0 * (double)uvt_v3_length(o) *
                 tan((double)cam->vfov_deg * 3.14159265358979323846 / 360.0) /
                 (height > 1 ? height : 1);
    uvt_vec3 d = uvt_v3_add(uvt_v3_scale(r, (uvt_real)(-dx * per)), uvt_v3_scale(s, (uvt_real)(dy * per)));
    cam->eye = uvt_v3_add(cam->eye, d);
    cam->look_at = uvt_v3_add(cam->look_at, d);
}

/* Zoom: the eye moves to factor times its distance from look_at. */
static void pv_zoom(uvt_camera *cam, double factor)
{
    uvt_vec3 o = uvt_v3_scale(uvt_v3_sub(cam->eye, cam->look_at), (uvt_real)factor);
    if (uvt_v3_length(o) > 1e-4) cam->eye = uvt_v3_add(cam->look_at, o);
}

void pv_command(pv_ui *ui, cli_preview_cmd cmd)
{
    const double step = 10.0 * 3.14159265358979323846 / 180.0;
    pv_view *v = &ui->view;
    switch (cmd) {
    case CLI_PREVIEW_NONE: return;
    case CLI_PREVIEW_NEAREST: v->filter = UVT_FILTER_NEAREST; break;
    case CLI_PREVIEW_BILINEAR: v->filter = UVT_FILTER_BILINEAR; break;
    case CLI_PREVIEW_FILTER_NEXT: {
        /* nearest -> bilinear -> trilinear -> ewa -> nearest, from the
         * filter now shown (the scene's, when not overridden and uniform) */
        int cur = v->filter != PV_KEEP ? v->filter : ui->scene_filter;
        v->filter = cur == PV_KEEP ? UVT_FILTER_NEAREST : (cur + 1) % 4;
        break;
    }
    case CLI_PREVIEW_WRAP_NEXT: {
        /* repeat -> clamp -> mirror, then back to the scene's own; when the
         * scene uses one mode X everywhere the cycle is X+1, X+2, scene (X). */
        int next = (v->wrap + 1) % 3;
        if (v->wrap == PV_KEEP)
            v->wrap = ui->scene_wrap == PV_KEEP ? UVT_WRAP_REPEAT : (ui->scene_wrap + 1) % 3;
        else if (ui->scene_wrap == PV_KEEP ? v->wrap == UVT_WRAP_MIRROR : next == ui->scene_wrap)
            v->wrap = PV_KEEP;
        else
            v->wrap = next;
        break;
    }
    case CLI_PREVIEW_AOV_NEXT: v->aov = (uvt_aov)(((int)v->aov + 1) % 6); break;
    case CLI_PREVIEW_AOV_PREV: v->aov = (uvt_aov)(((int)v->aov + 5) % 6); break;
    case CLI_PREVIEW_SPP_UP:
        if (v->spp >= UVT_RENDER_MAX_SPP) return;
        v->spp = v->spp * 2 < UVT_RENDER_MAX_SPP ? v->spp * 2 : UVT_RENDER_MAX_SPP;
        break;
    case CLI_PREVIEW_SPP_DOWN:
        if (v->spp <= 1) return;
        v->spp /= 2;
        break;
    case CLI_PREVIEW_RESET: v->camera = ui->home; break;
    case CLI_PREVIEW_SAVE:
        pv_save(ui);
        pv_update_title(ui);
        return;
    case CLI_PREVIEW_QUIT: ui->quit = true; return;
    case CLI_PREVIEW_ORBIT_LEFT: pv_orbit(&v->camera, step, 0); break;
    case CLI_PREVIEW_ORBIT_RIGHT: pv_orbit(&v->camera, -step, 0); break;
    case CLI_PREVIEW_ORBIT_UP: pv_orbit(&v->camera, 0, step); break;
    case CLI_PREVIEW_ORBIT_DOWN: pv_orbit(&v->camera, 0, -step); break;
    case CLI_PREVIEW_ZOOM_IN: pv_zoom(&v->camera, 1.0 / 1.25); break;
    case CLI_PREVIEW_ZOOM_OUT: pv_zoom(&v->camera, 1.25); break;
    }
    pv_request(ui);
    pv_update_title(ui);
}

/* Keys that type no character. */
static cli_preview_cmd pv_key_command(int key)
{
    switch (key) {
    case GLFW_KEY_ESCAPE: return CLI_PREVIEW_QUIT;
    case GLFW_KEY_LEFT: return CLI_PREVIEW_ORBIT_LEFT;
    case GLFW_KEY_RIGHT: return CLI_PREVIEW_ORBIT_RIGHT;
    case GLFW_KEY_UP: return CLI_PREVIEW_ORBIT_UP;
    case GLFW_KEY_DOWN: return CLI_PREVIEW_ORBIT_DOWN;
    case GLFW_KEY_PAGE_UP: return CLI_PREVIEW_ZOOM_IN;
    case GLFW_KEY_PAGE_DOWN: return CLI_PREVIEW_ZOOM_OUT;
    default: return CLI_PREVIEW_NONE;
    }
}

static void pv_on_char(GLFWwindow *win, unsigned int ch)
{
    pv_ui *ui = (pv_ui *)glfwGetWindowUserPointer(win);
    pv_command(ui, cli_preview_char_command(ch));
}

static void pv_on_key(GLFWwindow *win, int key, int scancode, int action, int mods)
{
    pv_ui *ui = (pv_ui *)glfwGetWindowUserPointer(win);
    (void)scancode;
    (void)mods;
    if (action == GLFW_PRESS || action == GLFW_REPEAT) pv_command(ui, pv_key_command(key));
}

static void pv_on_button(GLFWwindow *win, int button, int action, int mods)
{
    pv_ui *ui = (pv_ui *)glfwGetWindowUserPointer(win);
    if (action == GLFW_PRESS) {
        glfwGetCursorPos(win, &ui->mouse_x, &ui->mouse_y);
        if (button == GLFW_MOUSE_BUTTON_LEFT && !(mods & GLFW_MOD_SHIFT))
            ui->dragging_orbit = true;
        else if (button == GLFW_MOUSE_BUTTON_LEFT || button == GLFW_MOUSE_BUTTON_RIGHT ||
                 button == GLFW_MOUSE_BUTTON_MIDDLE)
            ui->dragging_pan = true;
    } else if (action == GLFW_RELEASE) {
        ui->dragging_orbit = ui->dragging_pan = false;
    }
}

static void pv_on_cursor(GLFWwindow *win, double x, double y)
{
    pv_ui *ui = (pv_ui *)glfwGetWindowUserPointer(win);
    double dx = x - ui->mouse_x, dy = y - ui->mouse_y;
    int ww, wh;
    ui->mouse_x = x;
    ui->mouse_y = y;
    if (!ui->dragging_orbit && !ui->dragging_pan) return;
    if (dx == 0 && dy == 0) return;
    glfwGetWindowSize(win, &ww, &wh);
    if (ui->dragging_orbit) {
        /* Half a turn per window width, the same rate vertically. */
        double per = 3.14159265358979323846 / (ww > 1 ? ww : 1);
        pv_orbit(&ui->view.camera, -dx * per, -dy * per);
    } else {
        pv_pan(&ui->view.camera, dx, dy, wh);
    }
    pv_request(ui);
    pv_update_title(ui);
}

static void pv_on_scroll(GLFWwindow *win, double xoff, double yoff)
{
    pv_ui *ui = (pv_ui *)glfwGetWindowUserPointer(win);
    (void)xoff;
    if (yoff == 0) return;
    pv_zoom(&ui->view.camera, pow(0.9, yoff));
    pv_request(ui);
    pv_update_title(ui);
}

void pv_input_attach(pv_ui *ui)
{
    glfwSetKeyCallback(ui->win, pv_on_key);
    glfwSetCharCallback(ui->win, pv_on_char);
    glfwSetMouseButtonCallback(ui->win, pv_on_button);
    glfwSetCursorPosCallback(ui->win, pv_on_cursor);
    glfwSetScrollCallback(ui->win, pv_on_scroll);
}

#endif
